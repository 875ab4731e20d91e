"""Rank policies on the versioned benchmark suite and write LEADERBOARD.md and a JSON file.

    .venv/bin/python baselines/leaderboard.py   # the reference policies on suite v2
    .venv/bin/python baselines/leaderboard.py --ppo out/ppo/model.zip
    .venv/bin/python baselines/leaderboard.py --seeds-per-entry 1 --max-steps 200  # smoke test
    .venv/bin/python baselines/leaderboard.py --policies apf_paper,apf_plus,apf_plus-attraction  # ablation
    .venv/bin/python baselines/leaderboard.py --combine a/leaderboard.json b/leaderboard.json
    .venv/bin/python baselines/leaderboard.py --policies "" --ppo new.zip --merge docs/leaderboard/leaderboard.json --out docs/leaderboard
    .venv/bin/python baselines/leaderboard.py --entries my_new_entry --seeds 0-9 --merge docs/leaderboard/leaderboard.json --out docs/leaderboard

Every policy plays every (entry, seed) of the suite file through the same ParallelEnv API
(``--combine`` writes one leaderboard from several runs' JSON files; ``--entries`` and
``--seeds`` play part of the suite, and ``--merge`` adds a run's episodes to an existing
leaderboard.json, replacing its episodes of the same policy, entry and seed, so that a new
policy or a new entry does not re-run the others; summary, pairs and bound are recomputed over
all episodes).
``--max-steps`` caps every entry's step limit (a smoke test: the numbers are then not the
suite's). A PPO checkpoint plays an entry whose observations have its shape; where they do not,
the entry is played with ``observation.target_slots`` set to the count that gives that shape
(``uav_info_env.train.sb3.target_slots_fitting``: the nearest targets fill the slots, extra slots are
masked padding) and the table says so; entries no slot count fits (other obstacle or UAV slot
counts) are listed as skipped, and its overall row is over the entries it played. A checkpoint
that records the env options it was trained with (``uav_info_env.train.checkpoint_env``: action
head, per-UAV distance budget, relative scale, slot counts) plays every entry with them set;
one without the record plays the entries as they are.

Two APF rows: ``apf_paper`` (eqs. (8)-(12) and Sec. IV as written plus Sec. V-A's per-sensor
zeroing, no value thresholds) and ``apf_plus`` (the planner's defaults, with the project's
extensions); ``apf_plus-<ext>`` drops one extension from apf_plus and ``apf_paper+<ext>`` adds one
to apf_paper, ``<ext>`` one of ``attraction``, ``escape``, ``zeroing`` (the ablation). ``apf`` is
``apf_plus``; ``oracle`` is the old name of ``privileged_routing`` (joint routing that knows every
target and obstacle from the start: not a fair competitor, and not an upper bound). The
**upper bound** row is no policy: per (entry, seed), a bound by proof on the headline from the
episode's start (``upper_bound.py``; every episode is checked against it).

An entry with ``layout = "per_seed"`` (procedural entries) plays a new map at every seed: its
generator seed is ``episode_seed(generate.seed, seed)``, recorded per episode as ``layout_seed``.
An entry may set ``distance_budget`` (m per UAV) and ``time_budget_s``; see docs/baselines.md for
every metric's definition and the reason for it. The headline is the entropy removed within the
distance budget as % of the episode's initial entropy.

Beside the means, the headline's interquartile mean (IQM) over every (entry, seed) with its 95 %
stratified bootstrap CI (seeds resampled within each entry), as rliable reports RL results
(``rl_stats.py``). Then, paired by (entry, seed), every pair of policies: one's headline minus
the other's, mean ± 95 % CI of the difference (n/a over one pair), in how many of the pairs
the first is ahead, tied and behind, and rliable's probability of improvement P(first > second)
with its stratified bootstrap CI. Plots (matplotlib) beside LEADERBOARD.md: per-entry bars with CIs, entropy vs
distance per policy, and the density sweep.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import threading
import tomllib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
from tqdm import tqdm

import uav_info_env as uie
from uav_info_env.cli import HelpFormatter
from uav_info_env.policies import APF_SETTINGS

sys.path.insert(0, str(Path(__file__).resolve().parent))  # the sibling module rl_stats.py
from rl_stats import iqm_ci, mean_ci, probability_of_improvement  # noqa: E402
from upper_bound import episode_bound  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_SUITE = ROOT / "baselines" / "suite_v2.toml"
DEFAULT_POLICIES = "random,greedy,informative_greedy,apf_paper,apf_plus,privileged_routing"
# Old policy names that still work.
POLICY_ALIASES = {"apf": "apf_plus", "oracle": "privileged_routing"}
# Labels of policies that are not fair competitors (they know more than the env shows).
NOT_FAIR = {"privileged_routing": "privileged_routing (knows all from the start; not a fair competitor)"}

METRICS = [
    ("budget_removed_pct", "removed within budget (% of initial)"),
    ("bits_per_100m_budget", "bits / 100 m (budget)"),
    ("removed_by_t_pct", "removed by T (% of initial)"),
    ("entropy_auc_pct", "area under removed-vs-time (%)"),
    ("time_to_half_s", "time to 50 % of initial (s)"),
    ("distance_to_half_m", "distance to 50 % of initial (m)"),
    ("entropy_removed_bits", "entropy removed (bits)"),
    ("entropy_removed_pct", "entropy removed (%)"),
    ("accuracy", "accuracy"),
    ("log_loss_bits", "log-loss of the true class (bits)"),
    ("distance_m", "distance (m)"),
    ("collisions", "collisions"),
    ("episode_return", "return"),
]
HEADLINE = "budget_removed_pct"
# Collisions by what was hit (the ``with`` of a collision event; fixed and moving obstacles apart).
COLLISION_KINDS = ("fixed_obstacle", "moving_obstacle", "uav", "ground", "out_of_bounds", "diverged")
DEFAULT_TIME_BUDGET_S = 60.0
HALF = 0.5  # the "X %" of time / distance to X % of the initial entropy


def pooled(values: list[float]) -> tuple[float, float]:
    """The mean of a policy's episodes over several entries and the half-width of its 95 %
    Student-t interval (`mean_ci`); the headline's IQM with its stratified bootstrap CI is
    reported beside it (`iqms`)."""
    return mean_ci(values)


def load_suite(path: Path) -> dict:
    with open(path, "rb") as f:
        suite = tomllib.load(f)
    for i, entry in enumerate(suite.get("entries", [])):
        if ("scenario" in entry) == ("generate" in entry):
            raise uie.ScenarioError(f"entries[{i}]: give exactly one of 'scenario' or 'generate'")
    return suite


def layout_seed(entry: dict, seed: int) -> int | None:
    """The generator seed of ``entry``'s map at episode seed ``seed``: ``episode_seed(generate.seed,
    seed)`` for ``layout = "per_seed"``; ``None`` for one fixed layout."""
    layout = entry.get("layout", "fixed")
    if layout not in ("fixed", "per_seed"):
        raise uie.ScenarioError(f"{entry['name']}.layout: must be \"fixed\" or \"per_seed\", got {layout!r}")
    if layout == "fixed":
        return None
    if "generate" not in entry:
        raise uie.ScenarioError(f"{entry['name']}.layout: \"per_seed\" needs a 'generate' entry")
    return uie.episode_seed(entry["generate"].get("seed", 0), seed)


def scenario_of(entry: dict, layout: int | None = None):
    """``entry``'s scenario (its map at ``layout``), with the entry's ``communication`` table,
    if any, as the scenario's ``[communication]`` section."""
    if "generate" in entry:
        spec = dict(entry["generate"])
        if layout is not None:
            spec["seed"] = layout
        scenario = uie.generate_scenario(**spec)
    else:
        scenario = uie.load_scenario(entry["scenario"])
    if "communication" in entry:
        scenario = scenario.replace({"communication": dict(entry["communication"])})
    return scenario


# The APF settings' `[planner]` fields and the extensions the ablation drops from apf_plus or
# adds to apf_paper.
APF_PAPER, APF_PLUS = APF_SETTINGS["apf_paper"], APF_SETTINGS["apf_plus"]
APF_EXTENSIONS = {"attraction": "attraction_min_value", "escape": "escape_min_value", "zeroing": "value_zeroing"}


def apf_planner(name: str) -> dict | None:
    """The `[planner]` overrides of APF policy ``name`` (apf_paper, apf_plus, apf_plus-<ext>,
    apf_paper+<ext>); ``None`` for a policy that is not an APF setting."""
    for base, sign, other, settings in (("apf_plus", "-", APF_PAPER, APF_PLUS), ("apf_paper", "+", APF_PLUS, APF_PAPER)):
        if name == base:
            return dict(settings)
        if name.startswith(base + sign):
            ext = name[len(base) + 1 :]
            if ext not in APF_EXTENSIONS:
                raise ValueError(f"policy: {name!r}: unknown extension {ext!r}; one of {sorted(APF_EXTENSIONS)}")
            field = APF_EXTENSIONS[ext]
            return dict(settings, **{field: other[field]})
    return None


class Skipped(Exception):
    """The policy cannot play this entry (a PPO checkpoint of another observation layout)."""


def make_policy(name: str, env, checkpoint: str | None):
    if name == "random":
        return uie.RandomPolicy(env)
    if name == "greedy":
        return uie.GreedyPolicy(env)
    if apf_planner(name) is not None:
        return uie.APFPolicy(env)
    if name == "informative_greedy":
        return uie.InformativeGreedyPolicy(env)
    if name == "privileged_routing":
        return uie.PrivilegedRoutingPolicy(env)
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


def checkpoint_env_options(checkpoint: str):
    """The env options a checkpoint records (`uav_info_env.train.checkpoint_env`), or ``None``: it
    then plays every entry's env as the entry defines it."""
    from uav_info_env.train.checkpoint_env import read_env_options

    return read_env_options(checkpoint)


def with_env_record(episode: dict, options) -> dict:
    """``episode`` with the checkpoint's env record (``env_options``) when it has one."""
    if options is not None:
        episode["env_options"] = options.record()
    return episode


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
    (cached in ``refits``); raises `Skipped` when no slot count fits."""
    planner = {f"planner__{k}": v for k, v in (apf_planner(name) or {}).items()}
    env = uie.parallel_env(scenario=scenario, max_steps=limit, **planner)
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


def collision_kind(event: dict, moving: set[int]) -> str:
    """What a collision event hit, one of :data:`COLLISION_KINDS`."""
    if event["with"] == "obstacle":
        return "moving_obstacle" if event["index"] in moving else "fixed_obstacle"
    return event["with"]


def first_reaching(trace: list[tuple[float, float, float]], goal: float, column: int) -> float:
    """The time (``column`` 0) or team distance (1) of the first step whose entropy is at most
    ``goal``; NaN when no step reaches it."""
    return next((row[column] for row in trace if row[2] <= goal + 1e-12), math.nan)


def removed_area(pct: list[float], max_steps: int) -> float:
    """The area under removed-vs-time as a mean (%): ``pct`` is the % of the initial entropy
    removed after each step (``pct[0]`` at the reset), held at its last value from the episode's
    end to the step limit ``max_steps`` (an episode that ends early keeps what it removed)."""
    steps = max(max_steps, len(pct) - 1, 1)
    return (sum(pct[1:]) + pct[-1] * (steps - (len(pct) - 1))) / steps


def run_episode(
    env,
    policy,
    seed: int,
    distance_budget: float = DEFAULT_DISTANCE_BUDGET,
    time_budget: float = DEFAULT_TIME_BUDGET_S,
) -> dict:
    """One episode's metrics (see docs/baselines.md); ``distance_budget`` is in metres per UAV,
    ``time_budget`` (the T of "removed by T") in seconds."""
    observations, _ = env.reset(seed=seed)
    policy.reset(seed=seed)
    world = env.world
    start = env.metrics()
    h0 = start["global_entropy"]
    spec = world.scenario.to_dict()
    obstacles = spec.get("obstacles", [])
    moving = {i for i, o in enumerate(obstacles) if o.get("motion", {}).get("kind", "static") != "static"}
    collisions = dict.fromkeys(COLLISION_KINDS, 0)
    # Sec. V-A: a target read by a sensor model cannot be made more certain by that model again;
    # a reading of a (sensor model, target) pair the team already has is a repeat.
    sensors = [json.dumps(u["sensor"], sort_keys=True) for u in spec["uavs"]]
    read: set[tuple[str, int]] = set()
    repeats = 0
    trace = [(0.0, 0.0, h0)]  # (time, team distance, global entropy)
    episode_return = 0.0
    while env.agents:
        actions = policy(observations)
        observations, rewards, _, _, _ = env.step(actions)
        episode_return += float(sum(rewards.values()))
        # A UAV-UAV collision is listed for both UAVs: count each event once.
        hits = {id(e): e for events in env.last_events.values() for e in events if e["type"] == "collision"}
        for e in hits.values():
            collisions[collision_kind(e, moving)] += 1
        readings = {id(e): e for events in env.last_events.values() for e in events if e["type"] == "measurement"}
        for e in sorted(readings.values(), key=lambda e: e["substep"]):
            key = (sensors[e["uav"]], e["target"])
            repeats += key in read
            read.add(key)
        m = env.metrics()
        trace.append((m["time"], float(np.sum(m["distance_per_uav"])), m["global_entropy"]))
    end = env.metrics()
    removed = h0 - end["global_entropy"]
    flown = [(d, h0 - h) for _, d, h in trace]
    distance = float(np.sum(end["distance_per_uav"]))
    uavs = len(end["distance_per_uav"])
    budget = distance_budget * uavs
    pct = [100.0 * (h0 - h) / h0 if h0 > 0 else math.nan for _, _, h in trace]
    true_p = [world.belief(t)[c - 1] for t, c in enumerate(world.true_classes())]
    return {
        "initial_entropy_bits": h0,
        "removed_at_distance_bits": [removed_within(flown, d * uavs) for d in CURVE_DISTANCES],
        "budget_removed_pct": 100.0 * removed_within(flown, budget) / h0 if h0 > 0 else math.nan,
        "bits_per_100m_budget": 100.0 * removed_within(flown, budget) / budget,
        "removed_by_t_pct": [p for (t, _, _), p in zip(trace, pct) if t <= time_budget + 1e-9][-1],
        "entropy_auc_pct": removed_area(pct, spec["max_steps"]),
        "time_to_half_s": first_reaching(trace, (1.0 - HALF) * h0, 0),
        "distance_to_half_m": first_reaching(trace, (1.0 - HALF) * h0, 1),
        "entropy_removed_bits": removed,
        "entropy_removed_pct": 100.0 * removed / h0 if h0 > 0 else math.nan,
        "accuracy": end["accuracy"],
        "log_loss_bits": float(np.mean([-math.log2(max(p, 1e-12)) for p in true_p])) if true_p else math.nan,
        "distance_m": distance,
        "bits_per_100m": 100.0 * removed / distance if distance > 0 else math.nan,
        "collisions": float(end["collisions"]),
        "collisions_by_kind": collisions,
        "local_minima_per_uav": local_minima_per_uav(policy, uavs),
        "episode_return": episode_return,
        "redundant_measurements": end["redundant_measurements"],
        "repeat_readings": repeats,
        "disagreement_bits": end["disagreement"],
        "messages": end["communication"]["messages"],
        "records_lost": end["communication"]["records_lost"],
    }


def local_minima_per_uav(policy, uavs: int) -> float:
    """The APF planner's local-minimum detections per UAV this episode (NaN for other policies)."""
    if not hasattr(policy, "local_minima_detected"):
        return math.nan
    return float(np.mean([policy.local_minima_detected(f"uav_{j}") for j in range(uavs)]))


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
    """One episode's view of a `_SharedForward`, on the reference policies' interface."""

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


def play_learned_entry(name: str, ckpt: str, scenarios: list, seeds: list[int], limit: int, refits: dict, key,
                       distance_budget: float = DEFAULT_DISTANCE_BUDGET,
                       time_budget: float = DEFAULT_TIME_BUDGET_S) -> tuple[dict[int, dict], int | None]:  # fmt: skip
    """Every seed's episode of a learned policy on one entry, played side by side (one thread
    per episode, each stepping its own ParallelEnv, on ``scenarios[k]`` for ``seeds[k]`` (one map
    per seed with ``layout = "per_seed"``), through `run_episode`), with one forward pass per step
    over all their live agents: the episodes and the target slots the checkpoint was refitted to.
    Raises `Skipped` as `open_policy` does."""
    env, policy, target_slots = open_policy(name, ckpt, scenarios[0], limit, refits, key)
    slots = {} if target_slots is None else {"observation__target_slots": target_slots}
    envs = [env] + [uie.parallel_env(scenario=sc, max_steps=limit, **slots) for sc in scenarios[1:]]
    shared = _SharedForward(policy.act, len(seeds))

    def play(k: int) -> dict:
        try:
            return run_episode(envs[k], _EpisodePolicy(envs[k], shared, k), seeds[k], distance_budget, time_budget)
        finally:
            shared.leave()
            envs[k].close()

    with ThreadPoolExecutor(max_workers=len(seeds)) as pool:
        episodes = list(pool.map(play, range(len(seeds))))
    return dict(zip(seeds, episodes)), target_slots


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
    by side with one forward pass per step (`play_learned_entry`), else one episode at a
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
    scenarios: dict[tuple[str, int | None], object] = {}
    refits: dict[tuple[str, str], int | None] = {}
    learned: dict[tuple[str, str], tuple[dict[int, dict], int | None] | Skipped] = {}

    records = {ckpt: checkpoint_env_options(ckpt) for _, ckpt in policies if ckpt is not None}

    def scenario_for(entry: dict, seed: int, ckpt: str | None = None):
        """The entry's map at ``seed``, with a checkpoint's recorded env options set (the env it
        was trained in)."""
        layout = layout_seed(entry, seed)
        if (entry["name"], layout) not in scenarios:
            scenarios[(entry["name"], layout)] = scenario_of(entry, layout)
        scenario = scenarios[(entry["name"], layout)]
        return scenario if records.get(ckpt) is None else records[ckpt].apply(scenario)

    bar = tqdm(jobs, unit="episode", file=sys.stderr)
    for name, ckpt, entry, seed in bar:
        bar.set_description(f"{name} on {entry['name']} seed {seed}")
        limit = entry["max_steps"] if max_steps is None else min(max_steps, entry["max_steps"])
        key = (name, entry["name"])
        layout = layout_seed(entry, seed)
        if batched_learned and ckpt is not None:
            if key not in learned:
                try:
                    seeds = entry["seeds"][:seeds_per_entry]
                    maps = [scenario_for(entry, s, ckpt) for s in seeds]
                    learned[key] = play_learned_entry(
                        name, ckpt, maps, seeds, limit, refits, key,
                        entry.get("distance_budget", distance_budget),
                        entry.get("time_budget_s", DEFAULT_TIME_BUDGET_S),
                    )
                except Skipped as exc:
                    learned[key] = exc
            played = learned[key]
            if isinstance(played, Skipped):
                skipped[name][entry["name"]] = str(played)
            else:
                episode = played[0][seed]
                episode.update(entry=entry["name"], seed=seed, layout_seed=layout, target_slots=played[1])
                results[name].append(with_env_record(episode, records.get(ckpt)))
            continue
        try:
            env, policy, target_slots = open_policy(name, ckpt, scenario_for(entry, seed, ckpt), limit, refits, key)
        except Skipped as exc:
            skipped[name][entry["name"]] = str(exc)
        else:
            budget = entry.get("distance_budget", distance_budget)
            time_budget = entry.get("time_budget_s", DEFAULT_TIME_BUDGET_S)
            episode = run_episode(env, policy, seed, budget, time_budget)
            episode.update(entry=entry["name"], seed=seed, layout_seed=layout, target_slots=target_slots)
            results[name].append(with_env_record(episode, records.get(ckpt)))
            env.close()
    return results, skipped


def upper_bounds(suite: dict, results: dict[str, list[dict]], distance_budget: float = DEFAULT_DISTANCE_BUDGET) -> list[dict]:
    """The headline's upper bound (`upper_bound.episode_bound`, by proof) of every (entry, seed)
    some policy played, in suite order: entry, seed, layout_seed, budget_removed_pct, bound_bits,
    initial_entropy_bits."""
    played = {(e["entry"], e["seed"]) for episodes in results.values() for e in episodes}
    bounds = []
    for entry in suite["entries"]:
        for seed in sorted(s for name, s in played if name == entry["name"]):
            layout = layout_seed(entry, seed)
            env = uie.parallel_env(scenario=scenario_of(entry, layout), max_steps=entry["max_steps"])
            bound = episode_bound(env, seed, entry.get("distance_budget", distance_budget))
            env.close()
            del bound["uavs_in_reach"]
            bounds.append(dict(bound, entry=entry["name"], seed=seed, layout_seed=layout))
    return bounds


def beating_the_bound(results: dict[str, list[dict]], bounds: list[dict]) -> dict[str, list[tuple[str, int]]]:
    """Per policy, the (entry, seed) pairs whose headline exceeds the upper bound (must be none;
    1e-9 points of rounding allowed)."""
    bound = {(b["entry"], b["seed"]): b[HEADLINE] for b in bounds}
    return {
        name: [(e["entry"], e["seed"]) for e in episodes if e[HEADLINE] > bound[(e["entry"], e["seed"])] + 1e-9]
        for name, episodes in results.items()
    }


def bound_lines(results: dict[str, list[dict]], bounds: list[dict]) -> list[str]:
    """The upper bound per entry beside each policy's mean, and each policy's gap to it."""
    if not bounds:
        return []
    by_pair = {(b["entry"], b["seed"]): b[HEADLINE] for b in bounds}
    beaten = beating_the_bound(results, bounds)
    lines = [
        "",
        "Upper bound (by proof; docs/baselines.md gives the argument): per (entry, seed), a number no "
        "policy's headline can exceed, computed from the start positions, the targets, their priors "
        "and true classes, the sensors and their fields of view. Per policy, the "
        "mean gap (bound minus headline, percentage points, over the pairs it played) and the pairs in "
        "which it exceeds the bound (0 by proof):",
        "",
        "| policy | gap to the upper bound (points) | pairs above the bound |",
        "|---|---|---|",
    ]
    for name, episodes in results.items():
        gaps = [by_pair[(e["entry"], e["seed"])] - e[HEADLINE] for e in episodes]
        lines.append(f"| {NOT_FAIR.get(name, name)} | {cell(mean_ci(gaps))} | {len(beaten[name])} |")
    return lines


def summarise(results: dict[str, list[dict]]) -> dict[str, dict[str, tuple[float, float]]]:
    """Per policy, every metric pooled over its episodes (`pooled`), and collisions by kind."""
    summary = {}
    for name, episodes in results.items():
        row = {key: pooled([e[key] for e in episodes]) for key, _ in METRICS}
        for kind in COLLISION_KINDS:
            row[f"collisions_{kind}"] = pooled([float(e["collisions_by_kind"][kind]) for e in episodes])
        row["local_minima_per_uav"] = pooled([e["local_minima_per_uav"] for e in episodes])
        summary[name] = row
    return summary



def by_entry(episodes: list[dict], key: str = HEADLINE, entries: list[str] | None = None) -> dict[str, list[float]]:
    """``{entry: [key of each seed]}`` (in seed order) over ``entries`` (default: those played)."""
    scores: dict[str, list[float]] = {}
    for e in sorted(episodes, key=lambda e: e["seed"]):
        if entries is None or e["entry"] in entries:
            scores.setdefault(e["entry"], []).append(e[key])
    return scores if entries is None else {entry: scores[entry] for entry in entries if entry in scores}


def iqms(results: dict[str, list[dict]], key: str = HEADLINE) -> dict[str, tuple[float, float, float]]:
    """Per policy, ``key``'s IQM over every (entry, seed) and its stratified bootstrap CI."""
    return {name: iqm_ci(by_entry(episodes, key)) for name, episodes in results.items() if episodes}


# The per-entry table's columns: the task's headline numbers.
ENTRY_METRICS = [
    ("budget_removed_pct", "removed within budget (% of initial)"),
    ("accuracy", "accuracy"),
    ("collisions", "collisions"),
]

def paired_values(results: dict[str, list[dict]], a: str, b: str, key: str = HEADLINE) -> list[tuple[str, float, float]]:
    """(entry, ``a``'s ``key``, ``b``'s) over the (entry, seed) pairs both played, in ``a``'s order."""
    theirs = {(e["entry"], e["seed"]): e[key] for e in results[b]}
    return [(e["entry"], e[key], theirs[(e["entry"], e["seed"])]) for e in results[a] if (e["entry"], e["seed"]) in theirs]


def paired_difference(results: dict[str, list[dict]], a: str, b: str, key: str = HEADLINE) -> dict | None:
    """``a``'s ``key`` minus ``b``'s over the (entry, seed) pairs both played: (mean, 95 % CI
    half-width) and the pairs in which ``a`` is ahead, tied and behind (None: no pair)."""
    diffs = [x - y for _, x, y in paired_values(results, a, b, key)]
    diffs = [d for d in diffs if math.isfinite(d)]
    if not diffs:
        return None
    common = [entry for entry in by_entry(results[a], key) if entry in by_entry(results[b], key)]
    return {
        "difference": mean_ci(diffs),
        "probability_of_improvement": probability_of_improvement(
            by_entry(results[a], key, common), by_entry(results[b], key, common)
        ),
        "ahead": sum(d > 0 for d in diffs),
        "tied": sum(d == 0 for d in diffs),
        "behind": sum(d < 0 for d in diffs),
    }


def all_pairs(results: dict[str, list[dict]], key: str = HEADLINE) -> dict[str, dict]:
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


def interval_cell(stats: tuple[float, float, float] | None) -> str:
    """``point [lower, upper]`` (a bootstrap interval), "–" when undefined."""
    if stats is None or math.isnan(stats[0]):
        return "–"
    return f"{stats[0]:.3g} [{stats[1]:.3g}, {stats[2]:.3g}]"


def markdown(
    suite: dict,
    results: dict[str, list[dict]],
    skipped: dict[str, dict[str, str]],
    max_steps: int | None,
    distance_budget: float = DEFAULT_DISTANCE_BUDGET,
    bounds: list[dict] | None = None,
) -> str:
    summary = summarise(results)
    bounds = bounds or []
    entries = [e["name"] for e in suite["entries"]]
    held_out = {e["name"]: e.get("held_out", False) for e in suite["entries"]}
    played = {name: sorted({sum(e["entry"] == entry for e in episodes) for entry in entries} - {0}) for name, episodes in results.items()}
    seeds = ", ".join(f"{name} {'/'.join(map(str, counts))}" for name, counts in played.items())
    cap = f" Step limits capped at {max_steps} (a smoke test, not the suite's numbers)." if max_steps else ""
    lines = [
        f"# Leaderboard (suite {suite['version']})",
        "",
        f"Mean ± 95 % CI (Student t) over each policy's episodes on the {len(entries)} suite "
        f"entries. Written by `baselines/leaderboard.py`.{cap} For the headline, also the interquartile mean (IQM, the mean of the middle 50 % of episodes) with its 95 % stratified bootstrap CI (seeds resampled within each entry; rliable). Headline: the entropy removed by the "
        "time the team has flown the entry's distance budget per UAV, as % of the episode's initial "
        "entropy (comparable across entries; a team that flies less keeps what it removed, so "
        "crashing or stopping earns nothing more). Removed by T: % of initial entropy removed by "
        "the entry's time budget; area: the mean over the step limit of the % removed so far (so "
        "hovering costs); time and distance to 50 % of the initial entropy are over the episodes "
        "that reach it (their count is in the JSON). Log-loss: mean over targets of −log2 of the "
        "belief's probability of the true class. CIs are \"n/a\" over a single episode. "
        "privileged_routing knows every target and obstacle from the start: not a fair competitor "
        "and not an upper bound. Entries marked held-out lie outside the training distribution "
        "(team size, target count or obstacle density); "
        f"seeds per entry played (the first of the suite's {max(len(e['seeds']) for e in suite['entries'])}): {seeds}.",
        "",
        "Plots beside this file: `entries.png` (per-entry headline with 95 % CIs), "
        "`entropy_vs_distance.png` (entropy removed vs distance flown per UAV, per policy) and "
        "`density.png` (the density sweep).",
        "",
        "| policy | episodes | removed within budget (% of initial), IQM [95 % CI] | "
        + " | ".join(label for _, label in METRICS) + " |",
        "|---" * (len(METRICS) + 3) + "|",
    ]
    iqm = iqms(results)
    for name, stats in summary.items():
        played = len(entries) - len(skipped[name])
        count = f"{len(results[name])}" + (f" ({played}/{len(entries)} entries)" if skipped[name] else "")
        label = NOT_FAIR.get(name, name)
        lines.append(
            f"| {label} | {count} | {interval_cell(iqm.get(name))} | "
            + " | ".join(cell(stats[k]) for k, _ in METRICS) + " |"
        )
    if bounds:
        headline = [b[HEADLINE] for b in bounds]
        scores = by_entry(bounds)
        lines.append(
            f"| **upper bound** (by proof, not a policy) | {len(bounds)} | {interval_cell(iqm_ci(scores))} | "
            + " | ".join(cell(mean_ci(headline)) if k == HEADLINE else "–" for k, _ in METRICS) + " |"
        )
    lines += ["", "Per entry (" + ", ".join(label for _, label in ENTRY_METRICS) + "; last column: the upper bound on the first):", ""]
    lines.append("| entry | " + " | ".join(summary) + (" | upper bound |" if bounds else " |"))
    lines.append("|---" * (len(summary) + 1 + bool(bounds)) + "|")
    for entry in entries:
        cells = []
        for name in summary:
            episodes = [e for e in results[name] if e["entry"] == entry]
            if not episodes:
                cells.append("skipped")
                continue
            cells.append(" / ".join(cell(mean_ci([e[k] for e in episodes])) for k, _ in ENTRY_METRICS))
        if bounds:
            cells.append(cell(mean_ci([b[HEADLINE] for b in bounds if b["entry"] == entry])))
        label = f"{entry} (held-out)" if held_out.get(entry) else entry
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    pairs = all_pairs(results)
    if pairs:
        lines += [
            "",
            "Every pair of policies, paired by (entry, seed): the first's headline (% of initial "
            "entropy removed within the budget) minus the second's (mean ± 95 % CI over the pairs), the pairs in which the first is ahead, "
            "tied and behind, and the probability of improvement P(first > second): the chance that "
            "the first's episode beats the second's on the same entry, averaged over entries, with "
            "its 95 % stratified bootstrap CI (rliable):",
            "",
            "| pair | difference (percentage points) | ahead | tied | behind | P(first > second) [95 % CI] |",
            "|---|---|---|---|---|---|",
        ]
        for pair, p in pairs.items():
            lines.append(
                f"| {pair} | {cell(p['difference'])} | {p['ahead']} | {p['tied']} | {p['behind']} "
                f"| {interval_cell(p['probability_of_improvement'])} |"
            )
    lines += bound_lines(results, bounds)
    lines += collision_and_minima_lines(summary)
    lines += ablation_lines(results)
    lines += density_lines(suite, results)
    for name, episodes in results.items():
        refit = {e["entry"]: e["target_slots"] for e in episodes if e.get("target_slots") is not None}
        if refit:
            played = ", ".join(f"{entry} ({slots})" for entry, slots in refit.items())
            lines += [
                "",
                f"{name} played {played} with that many target slots (`observation.target_slots`: "
                "the nearest targets, extra slots masked), to fit its observation shape.",
            ]
    lines += env_option_lines(results)
    for name, reasons in skipped.items():
        if reasons:
            lines += ["", f"{name} skipped {', '.join(reasons)}: {next(iter(reasons.values()))}"]
    return "\n".join(lines) + "\n"


def env_option_lines(results: dict[str, list[dict]]) -> list[str]:
    """A note per learned policy whose checkpoint records env options: the env it played every
    entry in. A record with no option set (or none) plays every entry as the entry defines it."""
    lines: list[str] = []
    for name, episodes in results.items():
        record = next((e["env_options"] for e in episodes if "env_options" in e), None) or {}
        options = ", ".join(f"{k} = {v}" for k, v in record.items() if k != "version")
        if options:
            lines += ["", f"{name} played every entry in the env it was trained in (its checkpoint's record): {options}."]
    return lines


def collision_and_minima_lines(summary: dict) -> list[str]:
    """Collisions per episode by what was hit, and APF local minima per UAV-episode."""
    lines = [
        "",
        "Collisions per episode by what was hit, and local minima detected per UAV-episode (APF "
        "settings only):",
        "",
        "| policy | " + " | ".join(COLLISION_KINDS) + " | local minima / UAV |",
        "|---" * (len(COLLISION_KINDS) + 2) + "|",
    ]
    for name, row in summary.items():
        cells = [cell(row[f"collisions_{kind}"]) for kind in COLLISION_KINDS]
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {cell(row['local_minima_per_uav'])} |")
    return lines


def ablation_lines(results: dict[str, list[dict]]) -> list[str]:
    """The APF ablation: each APF setting against apf_paper and apf_plus, paired by (entry, seed)."""
    settings = [n for n in results if apf_planner(n) is not None]
    if len(settings) < 2:
        return []
    lines = [
        "",
        "APF ablation, paired by (entry, seed) on the headline (percentage points; mean ± 95 % CI, "
        "pairs ahead/tied/behind), with pooled accuracy and collisions:",
        "",
        "| setting | attraction_min_value | escape_min_value | value_zeroing | − apf_paper | − apf_plus | accuracy | collisions |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for name in settings:
        planner = apf_planner(name)
        diffs = []
        for base in ("apf_paper", "apf_plus"):
            p = paired_difference(results, name, base) if base in results and base != name else None
            diffs.append("–" if p is None else f"{cell(p['difference'])} ({p['ahead']}/{p['tied']}/{p['behind']})")
        acc = pooled([e["accuracy"] for e in results[name]])
        col = pooled([e["collisions"] for e in results[name]])
        lines.append(
            f"| {name} | {planner['attraction_min_value']:g} | {planner['escape_min_value']:g} | "
            f"{planner['value_zeroing']} | {diffs[0]} | {diffs[1]} | {cell(acc)} | {cell(col)} |"
        )
    return lines


def density_lines(suite: dict, results: dict[str, list[dict]]) -> list[str]:
    """The density and clutter sweeps: per level, the headline per policy and APF local minima
    per UAV-episode."""
    info = entry_info(suite)
    levels = sorted((e for e in info if e["sweep"] in ("density", "clutter")), key=lambda e: (e["sweep"], e["density_per_ha"]))
    if not levels:
        return []
    names = list(results)
    apf = [n for n in names if apf_planner(n) is not None]
    lines = [
        "",
        "Density and clutter sweeps (fixed obstacles per hectare; maps = distinct layouts played): "
        "headline per policy, then local minima per UAV-episode for the APF settings:",
        "",
        "| entry | sweep | obstacles / ha | maps | " + " | ".join(names) + " | " + " | ".join(f"minima {n}" for n in apf) + " |",
        "|---" * (4 + len(names) + len(apf)) + "|",
    ]
    for level in levels:
        of = {n: [e for e in results[n] if e["entry"] == level["name"]] for n in names}
        maps = len({e["layout_seed"] for episodes in of.values() for e in episodes})
        cells = [cell(mean_ci([e[HEADLINE] for e in of[n]])) for n in names]
        cells += [cell(mean_ci([e["local_minima_per_uav"] for e in of[n]])) for n in apf]
        lines.append(f"| {level['name']} | {level['sweep']} | {level['density_per_ha']:g} | {maps} | " + " | ".join(cells) + " |")
    return lines


def entry_info(suite: dict) -> list[dict]:
    """Each entry's name, whether it is held out, its sweep and obstacle density (if any)."""
    return [
        {
            "name": e["name"],
            "held_out": e.get("held_out", False),
            "sweep": e.get("sweep"),
            "density_per_ha": e.get("density_per_ha"),
            "layout": e.get("layout", "fixed"),
            "distance_budget_m_per_uav": e.get("distance_budget"),
            "seeds": len(e["seeds"]),
        }
        for e in suite["entries"]
    ]


def write_plots(suite: dict, results: dict[str, list[dict]], out: Path, bounds: list[dict] | None = None) -> list[Path]:
    """entries.png (with the upper bound's mean per entry, if given), entropy_vs_distance.png and
    density.png into ``out`` (matplotlib, Agg)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    key = HEADLINE
    names = [n for n in results if results[n]]
    entries = entry_info(suite)
    written = []

    fig, ax = plt.subplots(figsize=(16, 5.5))
    width = 0.8 / max(1, len(names))
    colours = plt.get_cmap("tab20")
    for i, name in enumerate(names):
        stats = [mean_ci([e[key] for e in results[name] if e["entry"] == entry["name"]]) for entry in entries]
        xs = [j + (i - (len(names) - 1) / 2) * width for j in range(len(entries))]
        means = [m for m, _ in stats]
        errors = [0.0 if math.isnan(h) else h for _, h in stats]
        ax.bar(xs, means, width, yerr=errors, capsize=2, color=colours(i % 20), label=NOT_FAIR.get(name, name))
    if bounds:
        level = [mean_ci([b[key] for b in bounds if b["entry"] == entry["name"]])[0] for entry in entries]
        ax.hlines(level, [j - 0.45 for j in range(len(entries))], [j + 0.45 for j in range(len(entries))],
                  colors="black", linewidths=2, label="upper bound (by proof, mean)")  # fmt: skip
    ax.set_xticks(range(len(entries)))
    ax.set_xticklabels([e["name"] + (" *" if e["held_out"] else "") for e in entries], rotation=40, ha="right")
    ax.set_ylabel("removed within budget (% of initial), mean ± 95 % CI")
    ax.set_title(f"Suite {suite['version']} per entry (* held-out)")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    written.append(out / "entries.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4.5))
    for i, name in enumerate(names):
        curves = np.array(
            [[100.0 * r / e["initial_entropy_bits"] for r in e["removed_at_distance_bits"]] for e in results[name]]
        )
        ax.plot(CURVE_DISTANCES, curves.mean(axis=0), color=colours(i % 20), label=NOT_FAIR.get(name, name))
    ax.set_xlabel("distance flown per UAV (m)")
    ax.set_ylabel("entropy removed (% of initial), mean over episodes")
    ax.set_title(f"Entropy removed vs distance, all suite {suite['version']} entries")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    written.append(out / "entropy_vs_distance.png")
    fig.savefig(written[-1], dpi=120)
    plt.close(fig)

    sweep = sorted((e for e in entries if e["sweep"] == "density"), key=lambda e: e["density_per_ha"])
    if sweep:
        fig, ax = plt.subplots(figsize=(9, 4.5))
        for i, name in enumerate(names):
            stats = [mean_ci([e[key] for e in results[name] if e["entry"] == s["name"]]) for s in sweep]
            if all(math.isnan(m) for m, _ in stats):
                continue
            ax.errorbar(
                [s["density_per_ha"] for s in sweep],
                [m for m, _ in stats],
                yerr=[0.0 if math.isnan(h) else h for _, h in stats],
                marker="o",
                capsize=3,
                color=colours(i % 20),
                label=NOT_FAIR.get(name, name),
            )
        ax.set_xlabel("fixed obstacles per hectare")
        ax.set_ylabel("removed within budget (% of initial), mean ± 95 % CI")
        ax.set_title("Density sweep (fixed team)")
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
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
    """The episodes and skips of several runs' JSON files, joined by `merge` in the order given
    (a later file's episode replaces an earlier one of the same policy, entry and seed); the runs
    must have played entries of ``suite`` with the same step cap and budget as ``args`` (their
    seed counts may differ: the tables count each policy's episodes, pairs are over the seeds
    both played)."""
    results: dict[str, list[dict]] = {}
    skipped: dict[str, dict[str, str]] = {}
    names = {entry["name"] for entry in suite["entries"]}
    for path in paths:
        report = json.loads(path.read_text())
        run = (report["suite"], report["max_steps_cap"], report["distance_budget_m_per_uav"])
        wanted = (suite["version"], args.max_steps, args.distance_budget)
        if run != wanted:
            raise ValueError(f"{path}: run (suite, max_steps, budget) = {run}, expected {wanted}")
        played = {name: [] for name in report["episodes"]}
        for name, episodes in report["episodes"].items():
            for e in episodes:
                if e["entry"] not in names:
                    raise ValueError(f"{path}: {name} played entry {e['entry']!r}, which suite {suite['version']} does not have")
                # JSON null is an undefined statistic: NaN again.
                played[name].append({k: math.nan if v is None and k not in ("target_slots", "layout_seed") else v for k, v in e.items()})
        results, skipped = merge((results, skipped), (played, report["skipped"]), suite)
    return results, skipped


def parse_seeds(text: str) -> set[int]:
    """``"10-19"``, ``"0,3,5"`` or a mix (``"0-4,9"``) as a set of seeds."""
    seeds: set[int] = set()
    for part in text.split(","):
        lo, _, hi = part.strip().partition("-")
        try:
            first, last = int(lo), int(hi if hi else lo)
        except ValueError:
            raise ValueError(f"--seeds: {part!r} is not a seed or a range a-b of seeds") from None
        if last < first:
            raise ValueError(f"--seeds: empty range {part!r}")
        seeds.update(range(first, last + 1))
    return seeds


def select(suite: dict, entries: str | None, seeds: str | None) -> dict:
    """``suite`` restricted to the named ``entries`` (comma-separated) and, in each, to ``seeds``
    (`parse_seeds`); raises ValueError naming an entry the suite does not have."""
    names = {e["name"] for e in suite["entries"]}
    wanted = names if entries is None else {n.strip() for n in entries.split(",") if n.strip()}
    if unknown := sorted(wanted - names):
        raise ValueError(f"--entries: {', '.join(unknown)} not in suite {suite['version']} ({', '.join(sorted(names))})")
    keep = None if seeds is None else parse_seeds(seeds)
    chosen = [
        dict(e, seeds=[s for s in e["seeds"] if keep is None or s in keep]) for e in suite["entries"] if e["name"] in wanted
    ]
    return dict(suite, entries=chosen)


def merge(old: tuple[dict, dict], new: tuple[dict, dict], suite: dict) -> tuple[dict, dict]:
    """``old``'s (episodes, skipped) with ``new``'s: a new episode replaces the old one of the same
    policy, entry and seed; policies keep ``old``'s order, new ones come after, and each policy's
    episodes are in suite order."""
    results = {name: list(episodes) for name, episodes in old[0].items()}
    skipped = {name: dict(reasons) for name, reasons in old[1].items()}
    for name, episodes in new[0].items():
        fresh = {(e["entry"], e["seed"]) for e in episodes}
        kept = [e for e in results.get(name, []) if (e["entry"], e["seed"]) not in fresh]
        results[name] = kept + list(episodes)
        skipped.setdefault(name, {}).update(new[1].get(name, {}))
    order = {entry["name"]: i for i, entry in enumerate(suite["entries"])}
    for name, episodes in results.items():
        episodes.sort(key=lambda e: (order[e["entry"]], e["seed"]))
        # An entry a policy has played is no longer skipped (a run of an older checkpoint layout).
        for entry in {e["entry"] for e in episodes}:
            skipped.setdefault(name, {}).pop(entry, None)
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
    parser.add_argument("--entries", default=None, help="comma-separated suite entries to play (None: all)")
    parser.add_argument(
        "--seeds",
        default=None,
        help="the suite seeds to play, e.g. 10-19 or 0,3,5 (None: all; with --seeds-per-entry, of those the first K)",
    )
    parser.add_argument(
        "--merge",
        type=Path,
        default=None,
        help="a leaderboard.json of the same suite: its episodes and this run's are written together "
        "(this run's replace its episodes of the same policy, entry and seed; summary, pairs and "
        "upper bound recomputed over all); --out may be its folder",
    )
    parser.add_argument("--no-plots", action="store_true", help="skip the PNG plots (partial runs to be merged)")
    args = parser.parse_args(argv)

    suite = load_suite(args.suite)
    try:
        played_suite = select(suite, args.entries, args.seeds)
    except ValueError as exc:
        parser.error(str(exc))
    policies: list[tuple[str, str | None]] = [(POLICY_ALIASES.get(p, p), None) for p in args.policies.split(",") if p]
    policies += [(f"ppo:{Path(c).stem}", c) for c in args.ppo]
    if not (math.isfinite(args.distance_budget) and args.distance_budget > 0):
        parser.error(f"--distance-budget: must be > 0 m, got {args.distance_budget}")
    if args.combine:
        results, skipped = combine(args.combine, suite, args)
    else:
        results, skipped = evaluate(
            played_suite, policies, args.seeds_per_entry, args.max_steps, args.distance_budget,
            batched_learned=args.learned_episodes == "batched",
        )  # fmt: skip
        if args.merge is not None:
            results, skipped = merge(combine([args.merge], suite, args), (results, skipped), suite)

    args.out.mkdir(parents=True, exist_ok=True)
    bounds = upper_bounds(suite, results, args.distance_budget)
    text = markdown(suite, results, skipped, args.max_steps, args.distance_budget, bounds)
    (args.out / "LEADERBOARD.md").write_text(text)
    report = {
        "suite": suite["version"],
        "max_steps_cap": args.max_steps,
        "seeds_per_entry": args.seeds_per_entry,
        "distance_budget_m_per_uav": args.distance_budget,
        "summary": summarise(results),
        "iqm_headline": iqms(results),
        "entries": entry_info(suite),
        "paired": all_pairs(results),
        "upper_bound": {
            "mean": mean_ci([b[HEADLINE] for b in bounds]),
            "iqm": iqm_ci(by_entry(bounds)),
            "pairs_above_the_bound": beating_the_bound(results, bounds),
            "episodes": bounds,
        },
        "skipped": skipped,
        "episodes": results,
    }
    (args.out / "leaderboard.json").write_text(json.dumps(json_safe(report), indent=1, allow_nan=False))
    if not args.no_plots:
        write_plots(suite, results, args.out, bounds)
    print(text)
    print(f"wrote {args.out / 'LEADERBOARD.md'} and {args.out / 'leaderboard.json'}")


if __name__ == "__main__":
    main()
