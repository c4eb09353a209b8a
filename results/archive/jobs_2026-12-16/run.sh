#!/bin/bash
cd /work/main
A="table2 --env MPQ/BallInCupSparse-v0 --horizons 4 --episodes 2 --seeds 0 1 --eval-every 2 --eval-episodes 2 --test-episodes 4 --minibatches 20 --batch-size 64"
for round in 1 2; do
  rm -rf /tmp/jobsbench/serial$round /tmp/jobsbench/jobs$round
  s=$(date +%s.%N); OMP_NUM_THREADS=1 .venv/bin/python examples/paper_experiments.py $A --out /tmp/jobsbench/serial$round > /tmp/jobsbench/serial$round.log 2>&1; e=$(date +%s.%N)
  echo "round $round serial $(echo "$e - $s" | bc) s"
  s=$(date +%s.%N); OMP_NUM_THREADS=1 .venv/bin/python examples/paper_experiments.py $A --jobs 2 --out /tmp/jobsbench/jobs$round > /tmp/jobsbench/jobs$round.log 2>&1; e=$(date +%s.%N)
  echo "round $round jobs2 $(echo "$e - $s" | bc) s"
done
