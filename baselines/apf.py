"""Run the paper's APF planner on a scenario for N seeds and print the episode metrics.

    .venv/bin/python -m baselines.apf --scenario paper_heterogeneous --seeds 10
    .venv/bin/python -m baselines.apf --scenario paper_wall --seeds 20 --set planner__escape_enabled=false

Per seed: entropy before/after (bits), accuracy, measurements, distance flown, collisions,
simulated and wall time; then the means. ``--set key=value`` passes scenario overrides
(``planner__d0=6``, ``max_steps=2000``, …; values parsed as TOML-ish Python literals).

``--aims`` instead measures the paper's behaviours on the three paper scenarios over ``--seeds``
random starts, full dynamics, for each planner setting of ``--planner`` (``apf_paper``: the
paper as written plus Sec. V-A's rule; ``apf_plus``: the defaults, with the project's
extensions; both by default), and prints one line per aim with its figure:

    .venv/bin/python -m baselines.apf --aims --seeds 20
    .venv/bin/python -m baselines.apf --aims --seeds 20 --planner apf_paper --only paper_wall

- every scenario: collisions with fixed obstacles (aim 0) and bits removed per 100 m flown;
- ``paper_heterogeneous``: the share of the precise UAV's measurements that follow a wide reading
  of the same target (aim >= 90 %), and the precise UAV's distance flown before the first wide
  reading; once from the scenario's start boxes and once with the precise UAV started anywhere in
  the workspace (``paper_heterogeneous_anywhere``);
- ``paper_single``: the share of seeds in which all 10 targets are measured (aim >= 90 %);
- ``paper_wall``: where each UAV's first local-minimum detection fires (aim: at the wall, i.e.
  within d0 of it, never in the first seconds at the start), the share of seeds in which the
  hidden target is measured (aim >= 90 %) and the median time of that measurement, and the share
  of seeds in which the UAV that did not measure first does not cross the wall after the hidden
  target was measured (aim >= 90 %).
"""

from __future__ import annotations

import argparse
import ast
import statistics
import time

import numpy as np
import tomllib

import uav_info_env as uie
from uav_info_env.agents import agent_name
from uav_info_env.cli import HelpFormatter, progress, say
from uav_info_env.policies import APF_SETTINGS


def parse_overrides(pairs: list[str]) -> dict:
    overrides = {}
    for pair in pairs:
        key, _, text = pair.partition("=")
        if not key or not text:
            raise SystemExit(f"--set {pair!r}: expected key=value")
        lowered = {"true": "True", "false": "False"}.get(text.lower(), text)
        try:
            overrides[key] = ast.literal_eval(lowered)
        except (ValueError, SyntaxError):
            overrides[key] = text
    return overrides


WALL_X = 30.0  # paper_wall: the wall's plane (x, m)
PAPER_SCENARIOS = ("paper_heterogeneous", "paper_single", "paper_wall")
ANYWHERE = "paper_heterogeneous_anywhere"  # the precise UAV started anywhere in the workspace
TOGETHER_S = 10.0  # two crossings of the wall within this many seconds are "together"


def anywhere_overrides() -> dict:
    """paper_heterogeneous with the precise UAV's start region the whole workspace floor plan (at
    its altitude band), for Sec. V-B measured over random starts."""
    spec = uie.load_scenario("paper_heterogeneous").to_dict()
    lo, hi = spec["workspace"]["min"], spec["workspace"]["max"]
    region = spec["uavs"][1]["start_region"]
    region["min"] = [lo[0] + 2.0, lo[1] + 2.0, region["min"][2]]
    region["max"] = [hi[0] - 2.0, hi[1] - 2.0, region["max"][2]]
    return {"uavs": spec["uavs"]}


def play_traced(scenario: str, seed: int, **overrides) -> dict:
    """One APF episode on the bare World: per step the UAV positions, modes and local-minimum
    counts; every event with its time; the totals."""
    world = uie.World(uie.load_scenario(scenario, **overrides))
    world.reset(seed)
    policy = uie.APFPolicy(world, seed=seed)
    agents = [agent_name(j) for j in range(world.num_uavs)]
    positions, modes, minima, events = [world.configurations()[:, :3].copy()], [], [], []
    initial_entropy = world.total_entropy
    while not (world.terminated or world.truncated):
        result = world.step(policy.actions())
        events += [dict(e, time=world.time) for e in result["events"]]
        positions.append(world.configurations()[:, :3].copy())
        modes.append(list(policy.modes.values()))
        minima.append([policy.local_minima_detected(a) for a in agents])
    positions = np.array(positions)
    flown = np.concatenate(
        [np.zeros((1, world.num_uavs)), np.cumsum(np.linalg.norm(np.diff(positions, axis=0), axis=2), axis=0)]
    )
    static = [i for i, o in enumerate(_obstacle_specs(world)) if o.get("motion", {}).get("kind", "static") == "static"]
    return dict(
        world=world,
        dt=world.scenario.decision_period,
        positions=positions,
        flown=flown,
        modes=modes,
        minima=np.array(minima),
        events=events,
        bits=initial_entropy - world.total_entropy,
        fixed_collisions=sum(
            1 for e in events if e["type"] == "collision" and e["with"] == "obstacle" and e["index"] in static
        ),
    )


def _obstacle_specs(world) -> list[dict]:
    return tomllib.loads(world.scenario.to_toml()).get("obstacles", [])


def _measurements(trace: dict) -> list[dict]:
    return [e for e in trace["events"] if e["type"] == "measurement"]


def heterogeneous_figures(traces: list[dict]) -> dict:
    """Share of the precise UAV's (uav_1) measurements that follow a wide reading of the same
    target; its distance flown before the first wide reading (median and max over seeds)."""
    followed = total = 0
    before_first = []
    for trace in traces:
        wide_seen: set[int] = set()
        first_wide_step = None
        for e in _measurements(trace):
            if e["uav"] == 1:
                total += 1
                followed += e["target"] in wide_seen
            else:
                wide_seen.add(e["target"])
                if first_wide_step is None:
                    first_wide_step = round(e["time"] / trace["dt"])
        step = len(trace["flown"]) - 1 if first_wide_step is None else first_wide_step
        before_first.append(float(trace["flown"][step, 1]))
    return dict(
        precise_measurements=total,
        followed=followed,
        share=followed / max(total, 1),
        precise_distance_before_first_wide=before_first,
    )


def single_figures(traces: list[dict]) -> dict:
    complete = [len({e["target"] for e in _measurements(t)}) == t["world"].num_targets for t in traces]
    return dict(all_measured=sum(complete), share=sum(complete) / len(traces))


def wall_figures(traces: list[dict], d0: float) -> dict:
    """Where the first local minimum of each UAV fires (distance to the wall's plane, time), the
    hidden target's first measurement, and whether the other UAV crosses after it."""
    first_minima, measured_at, stayed = [], [], 0
    for trace in traces:
        minima = trace["minima"]
        for uav in range(minima.shape[1]):
            steps = np.flatnonzero(minima[:, uav] >= 1)
            if len(steps):
                k = steps[0]
                x = trace["positions"][k + 1, uav, 0]
                first_minima.append(dict(uav=uav, time=(k + 1) * trace["dt"], wall_gap=WALL_X - x))
        measurements = _measurements(trace)
        if not measurements:
            continue
        first = measurements[0]
        measured_at.append(first["time"])
        k = round(first["time"] / trace["dt"])
        others = [u for u in range(minima.shape[1]) if u != first["uav"]]
        x = trace["positions"][:, :, 0]
        crossed_later = any(x[k, u] < WALL_X and np.any(x[k:, u] > WALL_X + 0.5) for u in others)
        stayed += not crossed_later
    crossings = [crossing_times(t) for t in traces]
    both = [c for c in crossings if len(c) >= 2]
    together = [c for c in both if abs(c[1] - c[0]) <= TOGETHER_S]
    at_wall = [m for m in first_minima if m["wall_gap"] <= d0]
    return dict(
        first_minima=len(first_minima),
        first_minima_at_wall=len(at_wall),
        earliest_first_minimum=min((m["time"] for m in first_minima), default=float("nan")),
        hidden_measured=len(measured_at),
        share=len(measured_at) / len(traces),
        median_time=statistics.median(measured_at) if measured_at else float("nan"),
        second_stays=stayed,
        second_stays_share=stayed / max(len(measured_at), 1),
        both_cross=len(both),
        cross_together=len(together),
        crossing_gaps=[abs(c[1] - c[0]) for c in both],
    )


def crossing_times(trace: dict) -> list[float]:
    """The times (s) at which each UAV that crosses the wall first is east of its plane, sorted."""
    x = trace["positions"][:, :, 0]
    times = []
    for u in range(x.shape[1]):
        east = np.flatnonzero(x[:, u] > WALL_X + 0.5)
        if len(east):
            times.append(float(east[0] * trace["dt"]))
    return sorted(times)


def paper_aims(seeds: range, overrides: dict | None = None, scenarios=PAPER_SCENARIOS) -> dict:
    """The figures of every aim, per scenario, over `seeds` (see the module doc)."""
    results = {}
    for name in scenarios:
        scenario, extra = name, {}
        if name == ANYWHERE:
            scenario, extra = "paper_heterogeneous", anywhere_overrides()
        traces = [
            play_traced(scenario, seed, **(overrides or {}), **extra)
            for seed in progress(seeds, desc=name, unit="episode")
        ]
        distance = sum(float(t["flown"][-1].sum()) for t in traces)
        common = dict(
            seeds=len(traces),
            fixed_collisions=sum(t["fixed_collisions"] for t in traces),
            bits_per_100m=100.0 * sum(t["bits"] for t in traces) / max(distance, 1e-9),
        )
        if name in ("paper_heterogeneous", ANYWHERE):
            common.update(heterogeneous_figures(traces))
        elif name == "paper_single":
            common.update(single_figures(traces))
        elif name == "paper_wall":
            d0 = traces[0]["world"].scenario.to_dict()["planner"]["d0"]
            common.update(wall_figures(traces, d0))
        results[name] = common
    return results


def print_aims(results: dict) -> None:
    for name, r in results.items():
        print(
            f"{name}: {r['seeds']} seeds, {r['fixed_collisions']} collisions with fixed obstacles "
            f"(aim 0), {r['bits_per_100m']:.2f} bits / 100 m"
        )
        if name in ("paper_heterogeneous", ANYWHERE):
            d = r["precise_distance_before_first_wide"]
            print(
                f"  precise measurements after a wide reading of the same target: {r['followed']}/"
                f"{r['precise_measurements']} = {100 * r['share']:.0f} % (aim >= 90 %)"
            )
            print(
                f"  precise UAV's distance flown before the first wide reading: median "
                f"{statistics.median(d):.2f} m, max {max(d):.2f} m"
            )
        elif name == "paper_single":
            print(
                f"  all 10 targets measured: {r['all_measured']}/{r['seeds']} seeds = "
                f"{100 * r['share']:.0f} % (aim >= 90 %)"
            )
        elif name == "paper_wall":
            print(
                f"  first local minimum within d0 of the wall: {r['first_minima_at_wall']}/"
                f"{r['first_minima']} UAVs (aim: all), earliest at {r['earliest_first_minimum']:.1f} s"
            )
            print(
                f"  hidden target measured: {r['hidden_measured']}/{r['seeds']} seeds = "
                f"{100 * r['share']:.0f} % (aim >= 90 %), median time {r['median_time']:.1f} s"
            )
            print(
                f"  the other UAV does not cross after that measurement: {r['second_stays']}/"
                f"{r['hidden_measured']} = {100 * r['second_stays_share']:.0f} % (aim >= 90 %)"
            )
            gaps = r["crossing_gaps"]
            median = f", median gap {statistics.median(gaps):.1f} s" if gaps else ""
            print(
                f"  one at a time (Fig. 7): both UAVs cross in {r['both_cross']}/{r['seeds']} seeds, "
                f"{r['cross_together']} of them within {TOGETHER_S:g} s of each other (aim: 0){median}"
            )


def main(argv: list[str] | None = None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--scenario", default="paper_heterogeneous", help="built-in name or TOML path")
    parser.add_argument("--seeds", type=int, default=10, help="number of seeds")
    parser.add_argument("--first-seed", type=int, default=0, help="the first seed")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help="scenario override; repeatable")
    parser.add_argument("--aims", action="store_true", help="measure the paper's behaviours on the paper scenarios")
    parser.add_argument(
        "--only", action="append", choices=(*PAPER_SCENARIOS, ANYWHERE), help="with --aims: these scenarios only"
    )
    parser.add_argument(
        "--planner",
        action="append",
        choices=sorted(APF_SETTINGS),
        help="with --aims: these planner settings only (default both)",
    )
    args = parser.parse_args(argv)

    overrides = parse_overrides(args.set)
    if args.aims:
        seeds = range(args.first_seed, args.first_seed + args.seeds)
        everything = {}
        for setting in args.planner or ("apf_paper", "apf_plus"):
            planner = {f"planner__{k}": v for k, v in APF_SETTINGS[setting].items()}
            print(f"== {setting} ==")
            results = paper_aims(seeds, {**planner, **overrides}, tuple(args.only or (*PAPER_SCENARIOS, ANYWHERE)))
            print_aims(results)
            everything[setting] = results
        return [everything]
    rows = []
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    print(f"{'seed':>4} {'H0':>7} {'H':>7} {'acc':>5} {'meas':>4} {'dist m':>7} {'coll':>4} {'sim s':>6} {'wall s':>6}")
    for seed in progress(seeds, desc=args.scenario, unit="episode"):
        env = uie.parallel_env(args.scenario, **overrides)
        policy = uie.APFPolicy(env)
        observations, _ = env.reset(seed=seed)
        policy.reset(seed=seed)
        started = time.perf_counter()
        while env.agents:
            observations, *_ = env.step(policy(observations))
        wall = time.perf_counter() - started
        m = env.metrics()
        row = dict(m, seed=seed, wall=wall, distance=float(sum(m["distance_per_uav"])))
        rows.append(row)
        say(
            f"{seed:>4} {m['initial_global_entropy']:7.2f} {m['global_entropy']:7.2f} "
            f"{m['accuracy']:5.2f} {m['measurements']:4d} {row['distance']:7.1f} "
            f"{m['collisions']:4d} {m['time']:6.1f} {wall:6.2f}"
        )
    mean = lambda key: statistics.fmean(r[key] for r in rows)  # noqa: E731
    print(
        f"mean over {len(rows)} seeds: entropy {mean('initial_global_entropy'):.2f} -> "
        f"{mean('global_entropy'):.2f} bits, accuracy {mean('accuracy'):.2f}, "
        f"{mean('measurements'):.1f} measurements, {mean('distance'):.0f} m, "
        f"{sum(r['collisions'] for r in rows)} collisions in total, "
        f"{mean('time'):.0f} s simulated, {mean('wall'):.2f} s wall per episode"
    )
    return rows


if __name__ == "__main__":
    main()
