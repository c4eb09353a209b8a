#!/usr/bin/env bash
# Issue 47's test-start runs at the new defaults (ef01be4), on the committed runs' seeds and test starts, one core each.
set -euo pipefail
PY=.venv/bin/python
OUT=${OUT:-runs/retest}
pin() { taskset -c "${CORE:-0}" "$@"; }
case "${1:-}" in
  demo)  # make demo's command
    pin $PY examples/pendulum_demo.py --timesteps 4000 --seeds 0 1 2 --eval-episodes 10 --out "$OUT/demo" ;;
  fetch)  # Fig. 2's MPQ row (n_epochs = 4), tested on the 30 starts whose first 10 are Fig. 2's
    pin $PY examples/paper_experiments.py fig2 --env MPQ/FetchPushBlock-v0 --model-env-kwargs '{"model_substeps": 5}' \
      --agents mpq --horizons 10 --episodes 30 --seeds 0 1 2 --minibatches 8 --eval-every 5 --eval-episodes 5 \
      --test-episodes 30 --algo-kwargs '{"n_epochs": 4}' --out "$OUT/fetch" ;;
  t2)  # t2 AGENT SEED...: BallInCupSparse Table 2 at H = 4, 350 episodes, 100 test starts
    agent=$2; shift 2
    pin $PY examples/paper_experiments.py table2 --env MPQ/BallInCupSparse-v0 --agents "$agent" --horizons 4 \
      --episodes 350 --seeds "$@" --eval-every 50 --eval-episodes 40 --test-episodes 100 --out "$OUT/t2_bic" ;;
  *) echo "usage: retest.sh demo | fetch | t2 AGENT SEED..." >&2; exit 2 ;;
esac
