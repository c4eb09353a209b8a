#!/usr/bin/env bash
# Fig. 3, from the repository root: results/fig3/run.sh SEED... (logs in $LOGS, default logs/fig3): MPQ and MPPI
# (tested on the same starts, results/table2/mppi.yml) at H = 1, 2, 4 and 8 on BallInCupSparse's biased model.
set -euo pipefail
zoo() { .venv/bin/python -m sb3_mpq.zoo train --env MPQ/BallInCupSparse-v0 -f "${LOGS:-logs/fig3}" --resume "$@"; }
for seed in "$@"; do
  for horizon in 1 2 4 8; do
    zoo --algo mpq --seed "$seed" -conf results/fig3/mpq.yml -params "horizon:$horizon"
    zoo --algo mppi --seed "$seed" -conf results/table2/mppi.yml -params "horizon:$horizon"
  done
done
