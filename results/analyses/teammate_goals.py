"""How often two UAVs of a team head for the same target: a learned checkpoint against the
informative greedy on a suite entry.

    .venv/bin/python results/analyses/teammate_goals.py --entry procedural_8uav \
        --checkpoint results/checkpoints/dagger_velocity_entity_r4_s2.zip \
        --out results/analyses/teammate_goals_8uav.json

Neither policy's goal is observable from outside, so the goal is read from the flight: at every
step, a live UAV with budget left moving faster than 0.5 m/s heads for the nearest target still
above 0.5 bits whose horizontal bearing lies within 15 degrees of its horizontal velocity and
within 30 m (none if no target qualifies). Per episode it reports the share of heading UAV-steps
whose target some teammate heads for at the same step, and the same-sensor repeats within the
budget (a reading of a target by a sensor model the team already holds a reading of, as the
leaderboard counts them). For the informative greedy, whose planner assigns every UAV its own
target (its ``goals``), it also reports the share of heading UAV-steps whose heading target is the
UAV's actual goal, and the share whose actual goal another heading UAV also has: how far the flight-read
goal is from the planned one. The informative greedy flies its entry's env (as on the leaderboard),
the checkpoint the env it records; both are counted only while a UAV has flown less than the
checkpoint's distance budget. Mean ± 95 % CI over the seeds, and paired by seed.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
import uav_info_env as uie  # noqa: E402
from uav_info_env import suite as lb  # noqa: E402
from uav_info_env.benchmark.stats import mean_ci  # noqa: E402
from uav_info_env.cli import (
    HelpFormatter,  # noqa: E402
    needs_extra,  # noqa: E402
)

needs_extra("train", "torch", "stable_baselines3")

from uav_info_env.train.checkpoint_env import read_env_options  # noqa: E402
from uav_info_env.train.sb3 import PPOPolicy  # noqa: E402

MIN_SPEED = 0.5  # m/s
MAX_BEARING = math.radians(15.0)
MAX_RANGE = 30.0  # m
OPEN_BITS = 0.5  # a target below this entropy is not a goal


def heading_targets(world, moving: np.ndarray) -> np.ndarray:
    """Per UAV, the index of the target it heads for (-1: none), for the UAVs in ``moving``."""
    q, rates = world.configurations(), world.configuration_rates()
    targets = world.target_positions()[:, :2]
    open_ = world.entropies() > OPEN_BITS
    goals = np.full(len(q), -1)
    for i in np.flatnonzero(moving):
        v = rates[i, :2]
        speed = float(np.linalg.norm(v))
        if speed < MIN_SPEED:
            continue
        offset = targets - q[i, :2]
        dist = np.linalg.norm(offset, axis=1)
        cos = (offset @ v) / np.maximum(dist * speed, 1e-9)
        ok = open_ & (dist < MAX_RANGE) & (cos > math.cos(MAX_BEARING))
        if ok.any():
            goals[i] = int(np.flatnonzero(ok)[np.argmin(dist[ok])])
    return goals


def episode(env, policy, seed: int, budget: float) -> dict:
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    sensors = [json.dumps(u["sensor"], sort_keys=True) for u in env.scenario.to_dict()["uavs"]]
    read: set[tuple[str, int]] = set()
    heading = shared = repeats = matches = planned_shared = 0
    planned = hasattr(policy, "goals")
    while env.agents:
        moving = env.world.alive() & (env.metrics()["distance_per_uav"] < budget)
        goals = heading_targets(env.world, moving)
        aimed = goals[goals >= 0]
        heading += len(aimed)
        shared += int(sum(np.count_nonzero(aimed == g) > 1 for g in aimed))
        if planned:
            plan = [policy.goals.get(f"uav_{i}") for i in range(len(goals))]
            matches += sum(plan[i] == goals[i] for i in np.flatnonzero(goals >= 0))
            live_plan = [plan[i] for i in np.flatnonzero(goals >= 0) if plan[i] is not None]
            planned_shared += sum(live_plan.count(g) > 1 for g in live_plan)
        observations, *_ = env.step(policy(observations))
        readings = {id(e): e for events in env.last_events.values() for e in events if e["type"] == "measurement"}
        for e in sorted(readings.values(), key=lambda e: e["substep"]):
            if moving[e["uav"]]:
                key = (sensors[e["uav"]], e["target"])
                repeats += key in read
                read.add(key)
    env.close()
    share = (lambda n: n / heading) if heading else (lambda n: math.nan)
    result = {"seed": seed, "heading_steps": heading, "shared_share": share(shared), "repeat_readings": repeats}
    if planned:
        result |= {"heading_is_goal_share": share(matches), "goal_shared_share": share(planned_shared)}
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--suite", default="v2", help="a shipped suite (v0, v1, v2) or a suite file")
    parser.add_argument("--entry", default="procedural_8uav", help="suite entry")
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(10)), help="episode seeds")
    parser.add_argument(
        "--checkpoint",
        default=str(ROOT / "results" / "checkpoints" / "dagger_velocity_entity_r4_s2.zip"),
        help="learned checkpoint (its env record gives the action head and budget)",
    )
    parser.add_argument("--out", type=Path, default=None, help="write the figures as JSON here")
    args = parser.parse_args()
    options = read_env_options(args.checkpoint)
    budget = (options.budget_distance if options is not None else None) or lb.DEFAULT_DISTANCE_BUDGET
    entry = {e["name"]: e for e in lb.load_suite(args.suite)["entries"]}[args.entry]
    limit = entry.get("max_steps", 1200)
    runs: dict[str, list[dict]] = {"informative_greedy": [], "learned": []}
    for seed in args.seeds:
        scenario = lb.scenario_of(entry, lb.layout_seed(entry, seed))
        env = uie.parallel_env(scenario=scenario, max_steps=limit)
        runs["informative_greedy"].append(episode(env, uie.InformativeGreedyPolicy(env), seed, budget))
        learned_scenario = options.apply(scenario) if options is not None else scenario
        env = uie.parallel_env(scenario=learned_scenario, max_steps=limit)
        runs["learned"].append(episode(env, PPOPolicy(env, args.checkpoint), seed, budget))
    result: dict = {
        "entry": args.entry,
        "checkpoint": Path(args.checkpoint).name,
        "budget_m": budget,
        "seeds": args.seeds,
    }
    for key in ("shared_share", "repeat_readings"):
        for name, episodes in runs.items():
            result[f"{name}_{key}"] = mean_ci([e[key] for e in episodes])
        result[f"learned_minus_informative_greedy_{key}"] = mean_ci(
            [a[key] - b[key] for a, b in zip(runs["learned"], runs["informative_greedy"])]
        )
    for key in ("heading_is_goal_share", "goal_shared_share"):
        result[f"informative_greedy_{key}"] = mean_ci([e[key] for e in runs["informative_greedy"]])
    print(json.dumps(result, indent=1))
    result["episodes"] = runs
    if args.out is not None:
        args.out.write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
