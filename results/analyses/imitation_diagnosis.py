"""Where an imitation checkpoint loses to its teacher on a suite entry, measured on replays.

    .venv/bin/python results/analyses/imitation_diagnosis.py --entries paper_single paper_heterogeneous \
        --checkpoint results/checkpoints/dagger_velocity_entity_r4_s2.zip \
        --out results/analyses/diagnosis_r4_s2.json

For every seed of each entry (suite v2 by default) it plays the checkpoint in the env it records
(its action head and per-UAV distance budget), and at every step asks the expert (the informative
greedy, fed the same observations, so labelling the states the network reaches, as a DAgger round
does) what it would command. Per entry it reports, mean over the episodes:

- ``distance_m``, ``collisions``, ``budget_spent`` (share of episodes whose UAVs all flew the
  budget; the rest were stopped by a collision or the step limit) and ``stuck_s`` (seconds a live
  UAV with budget left moved slower than 0.5 m/s);
- ``targets_measured``: targets some UAV had measured within the budget, beside the teacher's in
  its own episode on the same seed (the teacher flown in the same env);
- ``label_mse``: the mean squared difference between the network's action and the expert's label
  (the imitation loss), ``opposed``: the share of steps whose commanded horizontal velocity points
  more than 90 degrees away from the label's, each also per quarter of the budget flown.
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
import uav_info_env as uie  # noqa: E402
from uav_info_env import suite as lb  # noqa: E402
from uav_info_env.cli import (
    HelpFormatter,  # noqa: E402
    needs_extra,  # noqa: E402
)

needs_extra("train", "torch", "stable_baselines3")

from uav_info_env.train.checkpoint_env import read_env_options  # noqa: E402
from uav_info_env.train.sb3 import PPOPolicy  # noqa: E402

STUCK_SPEED = 0.5  # m/s
QUARTERS = 4


def measured_targets(env) -> int:
    """Targets some UAV of the team has measured so far."""
    return int(np.any(env.world.measured_by(), axis=0).sum()) if env.world.num_uavs else 0


def teacher_targets(scenario, seed: int, limit: int) -> int:
    """Targets the informative greedy has measured when every UAV has flown the budget."""
    env = uie.parallel_env(scenario=scenario, max_steps=limit)
    expert = uie.InformativeGreedyPolicy(env)
    observations, _ = env.reset(seed=seed)
    expert.reset(seed=seed)
    while env.agents:
        observations, *_ = env.step(expert(observations))
    measured = measured_targets(env)
    env.close()
    return measured


def replay(scenario, checkpoint: str, seed: int, limit: int, budget: float) -> dict:
    """One episode of the checkpoint with the expert's label at every step."""
    env = uie.parallel_env(scenario=scenario, max_steps=limit)
    learned, expert = PPOPolicy(env, checkpoint), uie.InformativeGreedyPolicy(env)
    observations, _ = env.reset(seed=seed)
    expert.reset(seed=seed)
    errors: list[list[float]] = [[] for _ in range(QUARTERS)]
    opposed: list[list[float]] = [[] for _ in range(QUARTERS)]
    stuck, slow = 0.0, []
    while env.agents:
        acts, labels = learned(observations), expert(observations)
        flown = env.metrics()["distance_per_uav"]
        rates = env.world.configuration_rates()
        for agent in acts:
            j = env.agent_index(agent)
            a, y = np.asarray(acts[agent]), np.asarray(labels[agent], dtype=np.float64)
            q = min(int(QUARTERS * flown[j] / budget), QUARTERS - 1)
            errors[q].append(float(np.mean((a - y) ** 2)))
            norm = np.linalg.norm(a[:2]) * np.linalg.norm(y[:2])
            opposed[q].append(float(norm > 1e-6 and float(a[:2] @ y[:2]) < 0.0))
            slow.append(float(np.linalg.norm(rates[j, :3])) < STUCK_SPEED)
        before = env.world.time
        observations, *_ = env.step(acts)
        stuck += (env.world.time - before) * sum(slow)
        slow.clear()
    m, measured = env.metrics(), measured_targets(env)
    env.close()
    uavs = len(m["distance_per_uav"])
    return {
        "distance_m": float(np.sum(m["distance_per_uav"])),
        "collisions": float(m["collisions"]),
        "budget_spent": float(np.all(m["distance_per_uav"] >= budget - 1e-6)),
        "stuck_s": stuck / uavs,
        "targets_measured": measured,
        "label_mse": statistics.fmean(sum(errors, [])),
        "opposed": statistics.fmean(sum(opposed, [])),
        "label_mse_by_quarter": [statistics.fmean(e) if e else None for e in errors],
        "opposed_by_quarter": [statistics.fmean(o) if o else None for o in opposed],
    }


def mean_of(episodes: list[dict], key: str):
    values = [e[key] for e in episodes]
    if isinstance(values[0], list):
        return [
            statistics.fmean(v) if (v := [x[k] for x in values if x[k] is not None]) else None
            for k in range(len(values[0]))
        ]
    return statistics.fmean(values)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--suite", default="v2", help="a shipped suite (v0, v1, v2) or a suite file")
    parser.add_argument("--entries", nargs="+", default=["paper_single"], help="suite entries")
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(20)), help="episode seeds")
    parser.add_argument(
        "--checkpoint",
        default=str(ROOT / "results" / "checkpoints" / "dagger_velocity_entity_r4_s2.zip"),
        help="imitation checkpoint (its env record gives the action head and budget)",
    )
    parser.add_argument("--out", type=Path, default=None, help="write the figures as JSON here")
    args = parser.parse_args()
    options = read_env_options(args.checkpoint)
    if options is None or options.budget_distance is None:
        parser.error("--checkpoint: it records no distance budget (train with --budget-distance)")
    entries = {e["name"]: e for e in lb.load_suite(args.suite)["entries"]}
    result: dict = {"checkpoint": Path(args.checkpoint).name, "seeds": args.seeds, "entries": {}}
    for name in args.entries:
        entry = entries[name]
        limit = entry.get("max_steps", 1200)
        episodes, teacher = [], []
        for seed in args.seeds:
            scenario = options.apply(lb.scenario_of(entry, lb.layout_seed(entry, seed)))
            episodes.append(replay(scenario, args.checkpoint, seed, limit, options.budget_distance))
            teacher.append(teacher_targets(scenario, seed, limit))
        summary = {key: mean_of(episodes, key) for key in episodes[0]}
        summary["teacher_targets_measured"] = statistics.fmean(teacher)
        summary["episodes"] = episodes
        result["entries"][name] = summary
        print(name, json.dumps({k: v for k, v in summary.items() if k != "episodes"}), flush=True)
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
