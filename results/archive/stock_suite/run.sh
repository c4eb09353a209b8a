#!/bin/sh
# The stock suite: MPQ (generic defaults), MPPI at the same H on the same biased model and SAC (SB3's defaults,
# which rl-zoo3 keeps for these envs but for a learning_starts made for 1e6 steps) on the five envs of
# mpq_envs.stock_tasks, 3 seeds, equal real steps, tested on starts 2000-2009. Two queues, one per core, seed by seed
# (a stopped session leaves whole seeds); a rerun resumes (paper_experiments' checkpoints), then gathers each env.
# Usage: sh docs/results/stock_suite/run.sh OUT_DIR            (then traces.py OUT_DIR, plot.py)
set -e
out=${1:?give an output folder}
mkdir -p "$out"
py=${PY:-.venv/bin/python}
run() {  # env agent seed core
    task=$(echo "$1" | sed 's/-v5//')
    set -- "$@" $($py -c "from mpq_envs.stock_tasks import STOCK_TASKS as T; import gymnasium as gym, mpq_envs
n = T['$1'].steps // gym.spec('$1').max_episode_steps; print(n, max(1, n // 4))")
    uncertain=$($py -c "import json; from mpq_envs.stock_tasks import STOCK_TASKS; print(json.dumps(STOCK_TASKS['$1'].uncertain))")
    schedule=""  # the stock envs' schedule (RULE.md, decision.log); the harness's own is Algorithm 1's
    [ "$2" = mpq ] && schedule="--train-freq 1 --minibatches 1 --batch-size 128"
    taskset -c "$4" $py examples/paper_experiments.py fig2 --env MPQ/GymMujoco-v0 \
        --env-kwargs "{\"env_id\": \"$1\", \"uncertain\": $uncertain}" --agents "$2" --seeds "$3" --episodes "$5" \
        --eval-every "$5" --eval-episodes 1 --test-episodes 10 --checkpoint-every "$6" --no-best-test \
        --out "$out/$task" $schedule >> "$out/$task.log" 2>&1
}
gather() {
    task=$(echo "$1" | sed 's/-v5//')
    n=$($py -c "from mpq_envs.stock_tasks import STOCK_TASKS as T; import gymnasium as gym, mpq_envs
print(T['$1'].steps // gym.spec('$1').max_episode_steps)")
    uncertain=$($py -c "import json; from mpq_envs.stock_tasks import STOCK_TASKS; print(json.dumps(STOCK_TASKS['$1'].uncertain))")
    $py examples/paper_experiments.py fig2 --env MPQ/GymMujoco-v0 --env-kwargs "{\"env_id\": \"$1\", \"uncertain\": \
$uncertain}" --agents mpq mppi sac --seeds 0 1 2 --episodes "$n" --eval-every "$n" --eval-episodes 1 --test-episodes 10 \
        --no-best-test --gather --out "$out/$task" >> "$out/$task.log" 2>&1
}
if [ "${2:-}" = retest ]; then  # sh run.sh OUT retest Hopper-v5:0 ...: test SAC runs anew from their final models
    shift 2  # (those tested before 277947d sampled SAC's actions)
    for pair in "$@"; do
        rm -f "$out/$(echo "${pair%:*}" | sed 's/-v5//')/runs/sac_seed${pair#*:}.json"
        run "${pair%:*}" sac "${pair#*:}" 0
    done
    for env in Hopper-v5 HalfCheetah-v5 Pusher-v5 InvertedPendulum-v5 Reacher-v5; do gather $env; done
    exit
fi
(for seed in 0 1 2; do
    run Hopper-v5 mpq $seed 0; run HalfCheetah-v5 sac $seed 0; run HalfCheetah-v5 mppi $seed 0
    run Pusher-v5 mpq $seed 0; run InvertedPendulum-v5 mpq $seed 0; run Reacher-v5 sac $seed 0
    run Reacher-v5 mppi $seed 0
done) &
(for seed in 0 1 2; do
    run HalfCheetah-v5 mpq $seed 1; run Hopper-v5 sac $seed 1; run Hopper-v5 mppi $seed 1
    run Pusher-v5 sac $seed 1; run Pusher-v5 mppi $seed 1; run InvertedPendulum-v5 sac $seed 1
    run InvertedPendulum-v5 mppi $seed 1; run Reacher-v5 mpq $seed 1
done) &
wait
for env in Hopper-v5 HalfCheetah-v5 Pusher-v5 InvertedPendulum-v5 Reacher-v5; do gather $env; done
