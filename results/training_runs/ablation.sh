#!/usr/bin/env bash
# The reduced-budget ablation of docs/training_results.md: every arm of baselines/configs/ablation/ with
# seeds 0 and 1, one run after another under nice, then the leaderboard over all checkpoints on
# suite v1 (the first 3 seeds per entry, step limits capped at 600). Logs, eval.csv and run.json
# land here.
#   bash results/training_runs/ablation.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
logs=results/training_runs/ablation
mkdir -p "$logs"
checkpoints=()
for arm in entity entity_team entity_distance mlp ctde; do
    for seed in 0 1; do
        run="${arm}_s${seed}"
        nice .venv/bin/python baselines/ppo.py --config "baselines/configs/ablation/${arm}.toml" \
            --seed "$seed" --out "out/ablation/${run}" --no-progress > "${logs}/${run}.log" 2>&1
        cp "out/ablation/${run}/eval.csv" "${logs}/${run}_eval.csv"
        cp "out/ablation/${run}/run.json" "${logs}/${run}_run.json"
        cp "out/ablation/${run}/model.zip" "out/ablation/${run}.zip"
        checkpoints+=(--ppo "out/ablation/${run}.zip")
    done
done
nice .venv/bin/python baselines/leaderboard.py --policies greedy,apf "${checkpoints[@]}" \
    --seeds-per-entry 3 --max-steps 600 --out "${logs}/leaderboard" > "${logs}/leaderboard.log" 2>&1
