#!/usr/bin/env bash
# The ablation of the PPO fine-tune in docs/training_results.md ("PPO fine-tune of the imitation
# policy"): the shared critic warm-up (seeds 0 and 1), then each arm of
# baselines/configs/ablation/finetune/ from its seed's warm-up, two runs at a time (torch and
# the engine on one thread each, under nice), then checkpoints ranked on suite v2 and paired
# with the committed board.
#   bash results/training_runs/ablation_finetune.sh warmup
#   bash results/training_runs/ablation_finetune.sh train control_s0 anchor_s0 ...   # ARM_sSEED, in order
#   bash results/training_runs/ablation_finetune.sh rank K NAME...   # out/ablation_finetune/ckpt/NAME.zip, K seeds per entry
#                                                     # (WORKERS=N: N processes play the entries)
#   bash results/training_runs/ablation_finetune.sh table      # table.md: the runs ranked on all 20 seeds, paired
# Logs, eval.csv, updates.csv and run.json land in results/training_runs/ablation_finetune/,
# checkpoints in out/ablation_finetune/.
set -euo pipefail
cd "$(dirname "$0")/../.."
logs=results/training_runs/ablation_finetune
out=out/ablation_finetune
python=${PYTHON:-.venv/bin/python}
mkdir -p "$logs" "$out/ckpt"
export OMP_NUM_THREADS=1

keep() {  # run: its logs into the results folder, its final model into ckpt/
    local run=$1
    for f in eval.csv updates.csv run.json; do cp "$out/$run/$f" "$logs/${run}_$f"; done
    cp "$out/$run/model.zip" "$out/ckpt/$run.zip"
}

train() {  # ARM_sSEED
    local run=$1 arm=${1%_s*} seed=${1##*_s}
    /usr/bin/time -f "cpu_s %U user %S system, wall_s %e" -o "$logs/$run.time" \
        nice -n 10 "$python" -m baselines.ppo --config "baselines/configs/ablation/finetune/$arm.toml" --seed "$seed" \
        --init-from "$out/warmup_s$seed/model.zip" --out "$out/$run" --no-progress > "$logs/$run.log" 2>&1
    keep "$run"
}

case "${1:-}" in
warmup)
    for seed in 0 1; do
        nice -n 10 "$python" -m baselines.ppo --config baselines/configs/ablation/finetune/warmup.toml \
            --seed "$seed" --out "$out/warmup_s$seed" --no-progress > "$logs/warmup_s$seed.log" 2>&1 &
    done
    wait
    keep warmup_s0 && keep warmup_s1
    ;;
train)  # two runs at a time, the next one starting when either ends
    shift
    for run in "$@"; do
        while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n; done
        (train "$run" || echo "$run failed: see $logs/$run.log" >&2) &
    done
    wait
    ;;
rank)  # each checkpoint on suite v2, the first K seeds of every entry
    k=$2
    shift 2
    for name in "$@"; do
        /usr/bin/time -f "cpu_s %U user %S system, wall_s %e" -o "$logs/rank_k${k}_$name.time" \
            nice -n 10 "$python" -m uav_info_env.benchmark --policy "$out/ckpt/$name.zip" --seeds-per-entry "$k" \
            --workers "${WORKERS:-1}" --no-plots --no-progress --out "$out/rank_k$k/$name" > "$out/rank_k${k}_$name.log" 2>&1
        gzip -9c "$out/rank_k$k/$name/leaderboard.json" > "$logs/rank_k${k}_$name.json.gz"
    done
    ;;
table)  # the ablation table: every ranked run paired with the committed board (table.md)
    shift
    "$python" results/training_runs/ablation_finetune_table.py "$logs"/rank_k20_*.json.gz > "$logs/table.md"
    ;;
*)
    echo "usage: $0 warmup | train ARM_sSEED... | rank K NAME... | table" >&2
    exit 2
    ;;
esac
