#!/usr/bin/env bash
# Fig. 2, from the repository root: results/fig2/run.sh ENV_ID SEED... (logs in $LOGS, default logs/fig2).
# MPQ at the task's short H on the biased model; MPPI at that H and at H = 64, on the biased and the true model;
# on the pendulum, soft Q (H = 1) and SAC too. A run stopped midway continues where it was (--resume).
set -euo pipefail
env_id=$1; shift
zoo() { .venv/bin/python -m sb3_mpq.zoo train --env "$env_id" -f "${LOGS:-logs/fig2}" --resume "$@"; }
substeps=$([ "$env_id" = MPQ/FetchPushBlock-v0 ] && echo ", model_substeps=5" || true)
for seed in "$@"; do
  zoo --algo mpq --seed "$seed" -conf results/fig2/mpq.yml
  zoo --algo mppi --seed "$seed" -conf results/fig2/mppi.yml  # the task's H and biased model
  zoo --algo mppi --seed "$seed" -conf results/fig2/mppi.yml -params "model_env_kwargs:dict(dynamics='true'$substeps)"
  zoo --algo mppi --seed "$seed" -conf results/fig2/mppi.yml -params horizon:64
  zoo --algo mppi --seed "$seed" -conf results/fig2/mppi.yml -params horizon:64 \
    "model_env_kwargs:dict(dynamics='true'$substeps)"
  if [ "$env_id" = MPQ/PendulumSwingup-v0 ]; then
    zoo --algo softq --seed "$seed" -conf results/fig2/softq.yml
    zoo --algo sac --seed "$seed" -conf results/fig2/sac.yml
  fi
done
