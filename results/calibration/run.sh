#!/usr/bin/env bash
# Model calibration, from the repository root: results/calibration/run.sh ENV_ID SEED... (logs in $LOGS, default
# logs/calibration): MPQ with and without calibration, MPPI on the prior model and on the true one.
set -euo pipefail
env_id=$1; shift
zoo() { .venv/bin/python -m sb3_mpq.zoo train --env "$env_id" -f "${LOGS:-logs/calibration}" --resume "$@"; }
for seed in "$@"; do
  zoo --algo mpq --seed "$seed" -conf results/calibration/mpq.yml
  zoo --algo mpq --seed "$seed" -conf results/calibration/mpq.yml -params calibrate_model:False
  zoo --algo mppi --seed "$seed" -conf results/calibration/mppi.yml
  zoo --algo mppi --seed "$seed" -conf results/calibration/mppi.yml -params "model_env_kwargs:dict(dynamics='true')"
done
