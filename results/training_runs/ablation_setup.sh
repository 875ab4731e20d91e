#!/usr/bin/env bash
# The ablation of the PPO set-up in docs/training_results.md ("Ablation of the PPO set-up"): each arm of
# baselines/configs/ablation/setup/ (one change from the old set-up) trained with seeds 0 and 1
# side by side (two processes, torch and the engine on one thread each, under nice), then every
# checkpoint ranked on suite v1 (the first 3 seeds per entry, step limits capped at 600).
#   bash results/training_runs/ablation_setup.sh train baseline live_samples ...   # arms, in order
#   bash results/training_runs/ablation_setup.sh rank baseline live_samples ...    # greedy, APF with the first
#   bash results/training_runs/ablation_setup.sh combine                           # one leaderboard of all
# Logs, eval.csv and run.json land in results/training_runs/ablation_setup/, checkpoints in
# out/ablation_setup/.
set -euo pipefail
cd "$(dirname "$0")/../.."
logs=results/training_runs/ablation_setup
out=out/ablation_setup
mkdir -p "$logs" "$out"
export OMP_NUM_THREADS=1

train() {  # arm seed
    local run="$1_s$2"
    nice -n 10 .venv/bin/python baselines/ppo.py --config "baselines/configs/ablation/setup/$1.toml" \
        --seed "$2" --out "$out/$run" --no-progress > "$logs/$run.log" 2>&1
    cp "$out/$run/eval.csv" "$logs/${run}_eval.csv"
    cp "$out/$run/run.json" "$logs/${run}_run.json"
    cp "$out/$run/model.zip" "$out/$run.zip"
}

case "${1:-}" in
train)
    shift
    for arm in "$@"; do
        train "$arm" 0 & first=$!
        train "$arm" 1 & second=$!
        wait "$first" && wait "$second"
    done
    ;;
rank)  # the given arms' checkpoints, each arm a run of its own (greedy and APF with the first)
    shift
    policies=greedy,apf
    for arm in "$@"; do
        nice -n 10 .venv/bin/python baselines/leaderboard.py --suite baselines/suite_v1.toml \
            --policies "$policies" --ppo "$out/${arm}_s0.zip" --ppo "$out/${arm}_s1.zip" \
            --seeds-per-entry 3 --max-steps 600 --no-plots --out "$out/rank/$arm" > "$out/rank_$arm.log" 2>&1
        policies=""
    done
    ;;
combine)  # one leaderboard of every ranked arm
    nice -n 10 .venv/bin/python baselines/leaderboard.py --suite baselines/suite_v1.toml \
        --seeds-per-entry 3 --max-steps 600 --combine "$out"/rank/*/leaderboard.json \
        --out "$logs/leaderboard" > "$logs/leaderboard.log" 2>&1
    ;;
*)
    echo "usage: $0 train ARM... | rank ARM... | combine" >&2
    exit 2
    ;;
esac
