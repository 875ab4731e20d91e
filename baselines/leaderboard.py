"""Rank policies on the versioned benchmark suite and write LEADERBOARD.md and a JSON file.

    .venv/bin/python baselines/leaderboard.py   # random, greedy, informative greedy, APF, oracle
    .venv/bin/python baselines/leaderboard.py --ppo out/ppo/model.zip
    .venv/bin/python baselines/leaderboard.py --seeds-per-entry 1 --max-steps 200  # smoke test
    .venv/bin/python baselines/leaderboard.py --combine a/leaderboard.json b/leaderboard.json

Every policy plays every (entry, seed) of the suite file through the same ParallelEnv API
(``--combine`` writes one leaderboard from runs of disjoint policy sets made in parallel).
``--max-steps`` caps every entry's step limit (a smoke test: the numbers are then not the
suite's). A PPO checkpoint plays an entry whose observations have its shape; where they do not,
the entry is played with ``observation.target_slots`` set to the count that gives that shape
(``uav_info_env.train.sb3.target_slots_fitting``: the nearest targets fill the slots, extra slots are
masked padding) and the table says so; entries no slot count fits (other obstacle or UAV slot
counts) are listed as skipped, and its overall row is over the entries it played.
Per policy, the mean and 95 % confidence interval (Student t) over all episodes of: entropy
removed (bits and % of the initial entropy), classification accuracy (MAP class = truth), time to
90 % of the entropy the episode removes, distance flown (sum over UAVs), collisions, and the
episode return (sum over agents), plus entropy removed per distance flown, two ways:

- **bits / 100 m within a distance budget** (the headline, as informative path planning compares
  planners): the entropy the team has removed by the time it has flown ``--distance-budget``
  metres per UAV (default 100), per 100 m of that budget. A team that flies less (it crashed, or
  stopped) is still divided by the whole budget, so ending early earns nothing.
- **bits / 100 m over the episode**: all the entropy removed over all the distance flown. It
  rewards short episodes: the first targets are the cheapest, so a team that crashes after them
  scores higher than one that goes on to the far ones.

Then, paired by (entry, seed), every pair of policies: one's budget efficiency minus the
other's, mean ± 95 % CI of the difference (n/a over one pair), and in how many of the pairs the
first is ahead, tied and behind. The oracle knows everything from the start: an upper bound, not
a fair competitor. Plots (matplotlib) beside LEADERBOARD.md: per-entry bars with CIs, entropy vs
distance per policy, and the density sweep.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import threading
import time
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

import uav_info_env as uie
from uav_info_env.cli import HelpFormatter

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SUITE = ROOT / "baselines" / "suite_v1.toml"
DEFAULT_POLICIES = "random,greedy,informative_greedy,apf,oracle"
# Labels of policies that are not fair competitors (they know more than the env shows).
NOT_FAIR = {"oracle": "oracle (upper bound, not a fair competitor)"}

# Two-sided 95 % Student t quantiles t_{0.975, df} for df = 1..30; beyond, the normal's 1.96.
T_975 = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
    2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
]  # fmt: skip

METRICS = [
    ("entropy_removed_bits", "entropy removed (bits)"),
    ("entropy_removed_pct", "entropy removed (%)"),
    ("accuracy", "accuracy"),
    ("time_to_90pct_s", "time to 90 % (s)"),
    ("distance_m", "distance (m)"),
    ("bits_per_100m_budget", "bits / 100 m (budget)"),
    ("bits_per_100m", "bits / 100 m (episode)"),
    ("collisions", "collisions"),
    ("episode_return", "return"),
]


def mean_ci(values: list[float]) -> tuple[float, float]:
    """Mean and half-width of its 95 % confidence interval (NaN, printed "n/a", for a single
    value: one episode has no spread to estimate)."""
    finite = [v for v in values if math.isfinite(v)]
    if not finite:
        return math.nan, math.nan
    mean = statistics.fmean(finite)
    if len(finite) < 2:
        return mean, math.nan
    df = len(finite) - 1
    t = T_975[df - 1] if df <= len(T_975) else 1.96
    return mean, t * statistics.stdev(finite) / math.sqrt(len(finite))


def load_suite(path: Path) -> dict:
    with open(path, "rb") as f:
        suite = tomllib.load(f)
    for i, entry in enumerate(suite.get("entries", [])):
        if ("scenario" in entry) == ("generate" in entry):
            raise uie.ScenarioError(f"entries[{i}]: give exactly one of 'scenario' or 'generate'")
    return suite


def scenario_of(entry: dict):
    if "generate" in entry:
        return uie.generate_scenario(**entry["generate"])
    return uie.load_scenario(entry["scenario"])


class Skipped(Exception):
    """The policy cannot play this entry (a PPO checkpoint of another observation layout)."""


def make_policy(name: str, env, checkpoint: str | None):
    if name == "random":
        return uie.RandomPolicy(env)
    if name == "greedy":
        return uie.GreedyPolicy(env)
    if name == "apf":
        return uie.APFPolicy(env)
    if name == "informative_greedy":
        return uie.InformativeGreedyPolicy(env)
    if name == "oracle":
        return uie.OraclePolicy(env)
    if name.startswith("ppo"):
        from uav_info_env.train.sb3 import IncompatibleCheckpointError, PPOPolicy

        try:
            return PPOPolicy(env, checkpoint)
        except IncompatibleCheckpointError as exc:
            raise Skipped(str(exc)) from None
    raise ValueError(f"policy: unknown policy {name!r}")


DEFAULT_DISTANCE_BUDGET = 100.0  # m per UAV
# Distances flown per UAV (m) at which each episode's entropy removed is recorded (the curves).
CURVE_DISTANCES = [float(d) for d in range(0, 401, 20)]


def removed_within(trace: list[tuple[float, float]], budget: float) -> float:
    """The entropy removed (bits) by the last step at which the distance flown was still within
    ``budget`` (m); ``trace`` holds (distance flown, entropy removed) per step, from (0, 0)."""
    return max(removed for distance, removed in trace if distance <= budget)


def refit_target_slots(checkpoint: str | None, scenario) -> int | None:
    """The target slot count with which ``scenario``'s observations take the checkpoint's shape."""
    if checkpoint is None:
        return None
    from stable_baselines3 import PPO

    from uav_info_env.train.sb3 import target_slots_fitting

    shape = PPO.load(checkpoint, device="cpu").observation_space.shape
    return target_slots_fitting(shape, scenario)


def open_policy(name: str, ckpt: str | None, scenario, limit: int, refits: dict, key) -> tuple:
    """The env, the policy and the target slots it was refitted to (``None``: as the entry is).
    A checkpoint that does not fit the entry's observations is refitted once per ``key``
    (cached in ``refits``); raises :class:`Skipped` when no slot count fits."""
    env = uie.parallel_env(scenario=scenario, max_steps=limit)
    try:
        return env, make_policy(name, env, ckpt), None
    except Skipped:
        env.close()
        if key not in refits:
            refits[key] = refit_target_slots(ckpt, scenario)
        if refits[key] is None:
            raise
    env = uie.parallel_env(scenario=scenario, max_steps=limit, observation__target_slots=refits[key])
    return env, make_policy(name, env, ckpt), refits[key]


def run_episode(env, policy, seed: int, distance_budget: float = DEFAULT_DISTANCE_BUDGET) -> dict:
    """One episode's metrics; ``distance_budget`` is in metres per UAV."""
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    start = env.metrics()
    trace = [(0.0, 0.0, start["global_entropy"])]  # (time, team distance, global entropy)
    episode_return = 0.0
    while env.agents:
        actions = policy(observations)
        observations, rewards, _, _, _ = env.step(actions)
        episode_return += float(sum(rewards.values()))
        m = env.metrics()
        trace.append((m["time"], float(np.sum(m["distance_per_uav"])), m["global_entropy"]))
    end = env.metrics()
    removed = start["global_entropy"] - end["global_entropy"]
    t90 = math.nan
    if removed > 0:
        goal = start["global_entropy"] - 0.9 * removed
        t90 = next(t for t, _, h in trace if h <= goal + 1e-12)
    flown = [(d, start["global_entropy"] - h) for _, d, h in trace]
    distance = float(np.sum(end["distance_per_uav"]))
    uavs = len(end["distance_per_uav"])
    budget = distance_budget * uavs
    return {
        "initial_entropy_bits": start["global_entropy"],
        "removed_at_distance_bits": [removed_within(flown, d * uavs) for d in CURVE_DISTANCES],
        "entropy_removed_bits": removed,
        "entropy_removed_pct": 100.0 * removed / start["global_entropy"]
        if start["global_entropy"] > 0
        else math.nan,
        "accuracy": end["accuracy"],
        "time_to_90pct_s": t90,
        "distance_m": distance,
        "bits_per_100m_budget": 100.0 * removed_within(flown, budget) / budget,
        "bits_per_100m": 100.0 * removed / distance if distance > 0 else math.nan,
        "collisions": float(end["collisions"]),
        "episode_return": episode_return,
    }


# ----- Learned policies: an entry's episodes played side by side, one forward pass per step -----


class _SharedForward:
    """Joins the observations of episodes played in parallel threads into one forward pass per
    step: each step waits until every episode still running has submitted its agents'
    observations, then ``act`` runs once on their stack (in episode order, so the batch, and
    the result, do not depend on thread timing)."""

    def __init__(self, act, episodes: int) -> None:
        self.act = act
        self.running = episodes
        self.waiting: dict[int, np.ndarray] = {}
        self.results: dict[int, np.ndarray] = {}
        self.error: BaseException | None = None  # a failed forward pass fails every episode
        self.condition = threading.Condition()

    def submit(self, episode: int, observations: np.ndarray) -> np.ndarray:
        with self.condition:
            self.waiting[episode] = observations
            self._run_when_all_waiting()
            while episode not in self.results:
                if self.error is not None:
                    raise RuntimeError("the shared forward pass failed") from self.error
                self.condition.wait()
            return self.results.pop(episode)

    def leave(self) -> None:
        """An episode has ended (or failed): the others no longer wait for it."""
        with self.condition:
            self.running -= 1
            self._run_when_all_waiting()

    def _run_when_all_waiting(self) -> None:
        if self.error is not None or not self.waiting or len(self.waiting) < self.running:
            return
        order = sorted(self.waiting)
        stacks = [self.waiting.pop(k) for k in order]
        try:
            actions = self.act(np.concatenate(stacks))
        except BaseException as exc:
            self.error = exc
            self.condition.notify_all()
            raise
        bounds = np.cumsum([0] + [len(b) for b in stacks])
        self.results.update((k, actions[a:b]) for k, a, b in zip(order, bounds[:-1], bounds[1:]))
        self.condition.notify_all()


class _EpisodePolicy:
    """One episode's view of a :class:`_SharedForward`, on the reference policies' interface."""

    def __init__(self, env, shared: _SharedForward, episode: int) -> None:
        self.env, self.shared, self.episode = env, shared, episode

    def reset(self, seed: int | None = None) -> None:
        """Nothing to reset: the learned policy is memoryless."""

    def __call__(self, observations: dict) -> dict:
        agents = [a for a in self.env.agents if a in observations]
        if not agents:
            return {}
        actions = self.shared.submit(self.episode, np.stack([observations[a] for a in agents]))
        return dict(zip(agents, actions))


def play_learned_entry(name: str, ckpt: str, scenario, seeds: list[int], limit: int, refits: dict, key,
                       distance_budget: float = DEFAULT_DISTANCE_BUDGET) -> tuple[dict[int, dict], int | None]:  # fmt: skip
    """Every seed's episode of a learned policy on one entry, played side by side (one thread
    per episode, each stepping its own ParallelEnv through :func:`run_episode`), with one
    forward pass per step over all their live agents: the episodes and the target slots the
    checkpoint was refitted to. Raises :class:`Skipped` as :func:`open_policy` does."""
    env, policy, target_slots = open_policy(name, ckpt, scenario, limit, refits, key)
    slots = {} if target_slots is None else {"observation__target_slots": target_slots}
    envs = [env] + [uie.parallel_env(scenario=scenario, max_steps=limit, **slots) for _ in seeds[1:]]
    shared = _SharedForward(policy.act, len(seeds))

    def play(k: int) -> dict:
        try:
            return run_episode(envs[k], _EpisodePolicy(envs[k], shared, k), seeds[k], distance_budget)
        finally:
            shared.leave()
            envs[k].close()

    with ThreadPoolExecutor(max_workers=len(seeds)) as pool:
        episodes = list(pool.map(play, range(len(seeds))))
    return dict(zip(seeds, episodes)), target_slots


def progress(done: int, total: int, label: str, started: float) -> None:
    width = 30
    filled = int(width * done / max(total, 1))
    elapsed = time.perf_counter() - started
    eta = elapsed / done * (total - done) if done else 0.0
    sys.stderr.write(
        f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total} {label:<40.40} "
        f"{elapsed:6.0f}s elapsed, ~{eta:5.0f}s left"
    )
    sys.stderr.flush()


def evaluate(
    suite: dict,
    policies: list[tuple[str, str | None]],
    seeds_per_entry: int | None,
    max_steps: int | None = None,
    distance_budget: float = DEFAULT_DISTANCE_BUDGET,
    batched_learned: bool = True,
) -> tuple[dict[str, list[dict]], dict[str, dict[str, str]]]:
    """Every policy on every (entry, seed): the episodes per policy, and per policy the entries
    it skipped (with the reason). ``batched_learned``: a checkpoint plays an entry's seeds side
    by side with one forward pass per step (:func:`play_learned_entry`), else one episode at a
    time; the episodes are the same."""
    entries = suite["entries"]
    jobs = [
        (name, ckpt, entry, seed)
        for name, ckpt in policies
        for entry in entries
        for seed in entry["seeds"][:seeds_per_entry]
    ]
    results: dict[str, list[dict]] = {name: [] for name, _ in policies}
    skipped: dict[str, dict[str, str]] = {name: {} for name, _ in policies}
    scenarios = {entry["name"]: scenario_of(entry) for entry in entries}
    refits: dict[tuple[str, str], int | None] = {}
    started = time.perf_counter()
    learned: dict[tuple[str, str], tuple[dict[int, dict], int | None] | Skipped] = {}
    for done, (name, ckpt, entry, seed) in enumerate(jobs, 1):
        limit = entry["max_steps"] if max_steps is None else min(max_steps, entry["max_steps"])
        key = (name, entry["name"])
        if batched_learned and ckpt is not None:
            if key not in learned:
                try:
                    seeds = entry["seeds"][:seeds_per_entry]
                    learned[key] = play_learned_entry(
                        name, ckpt, scenarios[entry["name"]], seeds, limit, refits, key, distance_budget
                    )
                except Skipped as exc:
                    learned[key] = exc
            played = learned[key]
            if isinstance(played, Skipped):
                skipped[name][entry["name"]] = str(played)
            else:
                episode = played[0][seed]
                episode.update(entry=entry["name"], seed=seed, target_slots=played[1])
                results[name].append(episode)
            progress(done, len(jobs), f"{name} on {entry['name']} seed {seed}", started)
            continue
        try:
            env, policy, target_slots = open_policy(name, ckpt, scenarios[entry["name"]], limit, refits, key)
        except Skipped as exc:
            skipped[name][entry["name"]] = str(exc)
        else:
            episode = run_episode(env, policy, seed, distance_budget)
            episode.update(entry=entry["name"], seed=seed, target_slots=target_slots)
            results[name].append(episode)
            env.close()
        progress(done, len(jobs), f"{name} on {entry['name']} seed {seed}", started)
    sys.stderr.write("\n")
    return results, skipped


def summarise(results: dict[str, list[dict]]) -> dict[str, dict[str, tuple[float, float]]]:
    return {
        name: {key: mean_ci([e[key] for e in episodes]) for key, _ in METRICS}
        for name, episodes in results.items()
    }


# The per-entry table's columns: the task's headline numbers.
ENTRY_METRICS = [
    ("entropy_removed_bits", "bits"),
    ("bits_per_100m_budget", "bits / 100 m (budget)"),
    ("collisions", "collisions"),
]

def paired_difference(results: dict[str, list[dict]], a: str, b: str, key: str = "bits_per_100m_budget") -> dict | None:
    """``a``'s ``key`` minus ``b``'s over the (entry, seed) pairs both played: (mean, 95 % CI
    half-width) and the pairs in which ``a`` is ahead, tied and behind (None: no pair)."""
    theirs = {(e["entry"], e["seed"]): e[key] for e in results[b]}
    diffs = [e[key] - theirs[(e["entry"], e["seed"])] for e in results[a] if (e["entry"], e["seed"]) in theirs]
    diffs = [d for d in diffs if math.isfinite(d)]
    if not diffs:
        return None
    return {
        "difference": mean_ci(diffs),
        "ahead": sum(d > 0 for d in diffs),
        "tied": sum(d == 0 for d in diffs),
        "behind": sum(d < 0 for d in diffs),
    }


def all_pairs(results: dict[str, list[dict]], key: str = "bits_per_100m_budget") -> dict[str, dict]:
    """Every pair of policies, each later-listed policy against each earlier one ("a - b")."""
    names = list(results)
    pairs = {}
    for i, a in enumerate(names):
        for b in names[:i]:
            p = paired_difference(results, a, b, key)
            if p is not None:
                pairs[f"{a} - {b}"] = p
    return pairs


def cell(stats: tuple[float, float]) -> str:
    mean, half = stats
    if math.isnan(mean):
        return "–"
    return f"{mean:.3g} ± " + ("n/a" if math.isnan(half) else f"{half:.2g}")


def markdown(
    suite: dict,
    results: dict[str, list[dict]],
    skipped: dict[str, dict[str, str]],
    max_steps: int | None,
    distance_budget: float = DEFAULT_DISTANCE_BUDGET,
) -> str:
    summary = summarise(results)
    entries = [e["name"] for e in suite["entries"]]
    held_out = {e["name"]: e.get("held_out", False) for e in suite["entries"]}
    played = {name: sorted({sum(e["entry"] == entry for e in episodes) for entry in entries} - {0}) for name, episodes in results.items()}
    seeds = ", ".join(f"{name} {'/'.join(map(str, counts))}" for name, counts in played.items())
    cap = f" Step limits capped at {max_steps} (a smoke test, not the suite's numbers)." if max_steps else ""
    lines = [
        f"# Leaderboard (suite {suite['version']})",
        "",
        f"Mean ± 95 % CI (Student t) over each policy's episodes on the {len(entries)} suite "
        f"entries. Written by `baselines/leaderboard.py`.{cap} Budget: the entropy removed by the "
        f"time the team has flown {distance_budget:g} m per UAV, per 100 m of that budget (a team "
        "that flies less is still divided by the whole budget); episode: all the entropy removed "
        "over all the distance flown (higher for teams that crash early). CIs are \"n/a\" over a "
        "single episode. The oracle knows every target and obstacle from the start: an upper "
        "bound, not a fair competitor. Entries marked held-out lie outside the training "
        "distribution (team size, target count or obstacle density); "
        f"seeds per entry played (the first of the suite's {max(len(e['seeds']) for e in suite['entries'])}): {seeds}.",
        "",
        "Plots beside this file: `entries.png` (per-entry bits / 100 m (budget) with 95 % CIs), "
        "`entropy_vs_distance.png` (entropy removed vs distance flown per UAV, per policy) and "
        "`density.png` (the density sweep).",
        "",
        "| policy | episodes | " + " | ".join(label for _, label in METRICS) + " |",
        "|---" * (len(METRICS) + 2) + "|",
    ]
    for name, stats in summary.items():
        played = len(entries) - len(skipped[name])
        count = f"{len(results[name])}" + (f" ({played}/{len(entries)} entries)" if skipped[name] else "")
        label = NOT_FAIR.get(name, name)
        lines.append(f"| {label} | {count} | " + " | ".join(cell(stats[k]) for k, _ in METRICS) + " |")
    lines += ["", "Per entry (" + ", ".join(label for _, label in ENTRY_METRICS) + "):", ""]
    lines.append("| entry | " + " | ".join(summary) + " |")
    lines.append("|---" * (len(summary) + 1) + "|")
    for entry in entries:
        cells = []
        for name in summary:
            episodes = [e for e in results[name] if e["entry"] == entry]
            if not episodes:
                cells.append("skipped")
                continue
            cells.append(" / ".join(cell(mean_ci([e[k] for e in episodes])) for k, _ in ENTRY_METRICS))
        label = f"{entry} (held-out)" if held_out.get(entry) else entry
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    pairs = all_pairs(results)
    if pairs:
        lines += [
            "",
            "Every pair of policies, paired by (entry, seed): the first's bits / 100 m (budget) minus "
            "the second's (mean ± 95 % CI over the pairs), and the pairs in which the first is ahead, "
            "tied and behind:",
            "",
            "| pair | difference (bits / 100 m) | ahead | tied | behind |",
            "|---|---|---|---|---|",
        ]
        for pair, p in pairs.items():
            lines.append(f"| {pair} | {cell(p['difference'])} | {p['ahead']} | {p['tied']} | {p['behind']} |")
    for name, episodes in results.items():
        refit = {e["entry"]: e["target_slots"] for e in episodes if e.get("target_slots") is not None}
        if refit:
            played = ", ".join(f"{entry} ({slots})" for entry, slots in refit.items())
            lines += [
                "",
                f"{name} played {played} with that many target slots (`observation.target_slots`: "
                "the nearest targets, extra slots masked), to fit its observation shape.",
            ]
    for name, reasons in skipped.items():
        if reasons:
            lines += ["", f"{name} skipped {', '.join(reasons)}: {next(iter(reasons.values()))}"]
    return "\n".join(lines) + "\n"


def entry_info(suite: dict) -> list[dict]:
    """Each entry's name, whether it is held out, its sweep and obstacle density (if any)."""
    return [
        {
            "name": e["name"],
            "held_out": e.get("held_out", False),
            "sweep": e.get("sweep"),
            "density_per_ha": e.get("density_per_ha"),
            "seeds": len(e["seeds"]),
        }
        for e in suite["entries"]
    ]


def write_plots(suite: dict, results: dict[str, list[dict]], out: Path) -> list[Path]:
    """entries.png, entropy_vs_distance.png and density.png into ``out`` (matplotlib, Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    key = "bits_per_100m_budget"
    names = [n for n in results if results[n]]
    entries = entry_info(suite)
    written = []

    fig, ax = plt.subplots(figsize=(14, 5))
    width = 0.8 / max(1, len(names))
    for i, name in enumerate(names):
        stats = [mean_ci([e[key] for e in results[name] if e["entry"] == entry["name"]]) for entry in entries]
        xs = [j + (i - (len(names) - 1) / 2) * width for j in range(len(entries))]
        means = [m for m, _ in stats]
        errors = [0.0 if math.isnan(h) else h for _, h in stats]
        ax.bar(xs, means, width, yerr=errors, capsize=2, label=NOT_FAIR.get(name, name))
    ax.set_xticks(range(len(entries)))
    ax.set_xticklabels([e["name"] + (" *" if e["held_out"] else "") for e in entries], rotation=40, ha="right")
    ax.set_ylabel("bits / 100 m (budget), mean ± 95 % CI")
    ax.set_title(f"Suite {suite['version']} per entry (* held-out)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    written.append(out / "entries.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    for name in names:
        curves = np.array(
            [[100.0 * r / e["initial_entropy_bits"] for r in e["removed_at_distance_bits"]] for e in results[name]]
        )
        ax.plot(CURVE_DISTANCES, curves.mean(axis=0), label=NOT_FAIR.get(name, name))
    ax.set_xlabel("distance flown per UAV (m)")
    ax.set_ylabel("entropy removed (% of initial), mean over episodes")
    ax.set_title(f"Entropy removed vs distance, all suite {suite['version']} entries")
    ax.legend(fontsize=7)
    fig.tight_layout()
    written.append(out / "entropy_vs_distance.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)

    sweep = sorted((e for e in entries if e["sweep"] == "density"), key=lambda e: e["density_per_ha"])
    if sweep:
        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        for name in names:
            stats = [mean_ci([e[key] for e in results[name] if e["entry"] == s["name"]]) for s in sweep]
            if all(math.isnan(m) for m, _ in stats):
                continue
            ax.errorbar(
                [s["density_per_ha"] for s in sweep],
                [m for m, _ in stats],
                yerr=[0.0 if math.isnan(h) else h for _, h in stats],
                marker="o",
                capsize=3,
                label=NOT_FAIR.get(name, name),
            )
        ax.set_xlabel("fixed obstacles per hectare")
        ax.set_ylabel("bits / 100 m (budget), mean ± 95 % CI")
        ax.set_title("Density sweep (fixed team)")
        ax.legend(fontsize=7)
        fig.tight_layout()
        written.append(out / "density.png")
        fig.savefig(written[-1], dpi=120)
        plt.close(fig)
    return written


def json_safe(value):
    """NaN (an undefined statistic) as JSON null, so the file is strict JSON."""
    if isinstance(value, float) and math.isnan(value):
        return None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_safe(v) for v in value]
    return value


def combine(paths: list[Path], suite: dict, args) -> tuple[dict[str, list[dict]], dict[str, dict[str, str]]]:
    """The episodes and skips of several runs' JSON files (each run's policies, in order, a
    policy's episodes from several runs joined in suite order); the runs must have played
    entries of ``suite`` with the same step cap and budget as ``args`` (their seed counts may
    differ: the tables count each policy's episodes, pairs are over the seeds both played)."""
    results: dict[str, list[dict]] = {}
    skipped: dict[str, dict[str, str]] = {}
    for path in paths:
        report = json.loads(path.read_text())
        run = (report["suite"], report["max_steps_cap"], report["distance_budget_m_per_uav"])
        wanted = (suite["version"], args.max_steps, args.distance_budget)
        if run != wanted:
            raise ValueError(f"{path}: run (suite, max_steps, budget) = {run}, expected {wanted}")
        for name, episodes in report["episodes"].items():
            # JSON null is an undefined statistic: NaN again. A policy may come in several runs
            # (each on part of the suite's entries).
            results.setdefault(name, []).extend(
                {k: math.nan if v is None and k != "target_slots" else v for k, v in e.items()} for e in episodes
            )
            skipped.setdefault(name, {}).update(report["skipped"][name])
    order = {entry["name"]: i for i, entry in enumerate(suite["entries"])}
    for episodes in results.values():
        episodes.sort(key=lambda e: (order[e["entry"]], e["seed"]))
    return results, skipped


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=HelpFormatter)
    parser.add_argument("--suite", type=Path, default=DEFAULT_SUITE, help="the suite (TOML)")
    parser.add_argument("--policies", default=DEFAULT_POLICIES, help="comma-separated reference policies")
    parser.add_argument("--ppo", action="append", default=[], help="PPO checkpoint (.zip); repeatable")
    parser.add_argument("--seeds-per-entry", type=int, default=None, help="the first K seeds of each entry (None: all)")
    parser.add_argument("--max-steps", type=int, default=None, help="cap every entry's step limit (smoke tests; None: no cap)")
    parser.add_argument(
        "--distance-budget",
        type=float,
        default=DEFAULT_DISTANCE_BUDGET,
        help="m per UAV for the budgeted bits / 100 m",
    )
    parser.add_argument(
        "--learned-episodes",
        choices=("batched", "sequential"),
        default="batched",
        help="batched: a checkpoint plays an entry's seeds side by side, one forward pass per step; "
        "sequential: one episode at a time (same episodes, slower)",
    )
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "leaderboard", help="output folder")
    parser.add_argument(
        "--combine",
        type=Path,
        nargs="+",
        help="leaderboard.json files of runs of the same suite with other policies (run in parallel): "
        "write one leaderboard of all their episodes instead of playing",
    )
    args = parser.parse_args(argv)

    suite = load_suite(args.suite)
    policies: list[tuple[str, str | None]] = [(p, None) for p in args.policies.split(",") if p]
    policies += [(f"ppo:{Path(c).stem}", c) for c in args.ppo]
    if not (math.isfinite(args.distance_budget) and args.distance_budget > 0):
        parser.error(f"--distance-budget: must be > 0 m, got {args.distance_budget}")
    if args.combine:
        results, skipped = combine(args.combine, suite, args)
    else:
        results, skipped = evaluate(
            suite, policies, args.seeds_per_entry, args.max_steps, args.distance_budget,
            batched_learned=args.learned_episodes == "batched",
        )  # fmt: skip

    args.out.mkdir(parents=True, exist_ok=True)
    text = markdown(suite, results, skipped, args.max_steps, args.distance_budget)
    (args.out / "LEADERBOARD.md").write_text(text)
    report = {
        "suite": suite["version"],
        "max_steps_cap": args.max_steps,
        "seeds_per_entry": args.seeds_per_entry,
        "distance_budget_m_per_uav": args.distance_budget,
        "summary": summarise(results),
        "entries": entry_info(suite),
        "paired": all_pairs(results),
        "skipped": skipped,
        "episodes": results,
    }
    (args.out / "leaderboard.json").write_text(json.dumps(json_safe(report), indent=1, allow_nan=False))
    write_plots(suite, results, args.out)
    print(text)
    print(f"wrote {args.out / 'LEADERBOARD.md'} and {args.out / 'leaderboard.json'}")


if __name__ == "__main__":
    main()
