#!/usr/bin/env bash
# The deciding runs of RULE.md, one core each (taskset), from the repository root.
set -euo pipefail
PY=.venv/bin/python
OUT=${OUT:-runs/q_targets}
case "${1:-}" in
  pendulum)
    taskset -c "${CORE:-0}" $PY examples/pendulum_demo.py --timesteps 4000 --seeds 100 101 102 \
      --config '{"q_targets": "replan"}' '{"q_targets": "warm"}' '{"q_targets": "replay"}' \
      --eval-episodes 10 --test-seed 3000 --out "$OUT/pendulum" ;;
  bic)  # bic SCHEME SEED...
    scheme=$2; shift 2
    taskset -c "${CORE:-0}" $PY examples/paper_experiments.py fig2 --env MPQ/BallInCupSparse-v0 --agents mpq \
      --episodes 100 --seeds "$@" --test-seed 1000 --test-episodes 40 --eval-episodes 40 --eval-every 25 \
      --algo-kwargs "{\"q_targets\": \"$scheme\"}" --out "$OUT/bic_$scheme" ;;
  *) echo "usage: run.sh pendulum | bic SCHEME SEED..." >&2; exit 2 ;;
esac
