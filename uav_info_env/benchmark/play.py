"""Playing the suite: every policy on every (entry, seed), an entry's seeds side by side.

An entry's seeds are played together, one ParallelEnv per seed (each on its own map with
``layout = "per_seed"``), stepped in lockstep: the policy's `Actor` is asked once per step for
every running world (one forward pass for a learned policy, one ``act_batch`` call for a batched
Python policy, one call per world otherwise). Worlds are independent and seeded by their episode
seed, so the episodes are those of playing each seed alone.

The (policy, entry) jobs run in this process (``workers=1``), over local processes
(``workers > 1``; each opens the policy once) or over a Ray cluster (``use_ray=True``; Ray's
``RAY_ADDRESS`` or a local instance); results are gathered in suite order, so they do not
depend on where or in which order the jobs ran.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from multiprocessing import get_context
from typing import Any

import numpy as np

from ..envs.parallel import parallel_env
from ..suite import DEFAULT_DISTANCE_BUDGET, DEFAULT_TIME_BUDGET_S, Suite, entry_budgets, layout_seed, scenario_of
from .errors import PolicyError
from .metrics import EpisodeTracker
from .policy import BoardPolicy, Incompatible
from .specs import open_policy

__all__ = ["Played", "play", "play_entry", "run_episode"]


@dataclass
class Played:
    """One policy's episodes (suite order) and the entries it cannot play (with the reason)."""

    episodes: list[dict[str, Any]] = field(default_factory=list)
    incompatible: dict[str, str] = field(default_factory=dict)


def play_entry(
    policy: BoardPolicy,
    entry: dict[str, Any],
    seeds: list[int],
    max_steps: int | None = None,
    distance_budget: float | None = None,
) -> list[dict[str, Any]]:
    """The episodes of ``policy`` on ``entry`` at ``seeds``, played side by side; raises
    `Incompatible` when the policy cannot play the entry. ``max_steps`` caps the entry's step
    limit; ``distance_budget`` (m per UAV) applies where the entry sets none."""
    budget, time_budget = entry_budgets(entry) if distance_budget is None else entry_budgets(entry, distance_budget)
    limit = entry["max_steps"] if max_steps is None else min(max_steps, entry["max_steps"])
    layouts = [layout_seed(entry, s) for s in seeds]
    scenarios = [policy.scenario(scenario_of(entry, layout)) for layout in layouts]
    kwargs = policy.env_kwargs(scenarios[0])
    envs = [parallel_env(scenario=sc, max_steps=limit, **kwargs) for sc in scenarios]
    try:
        actor = policy.actor(envs, budget)
        observations = [env.reset(seed=seed)[0] for env, seed in zip(envs, seeds)]
        actor.reset(list(seeds))
        trackers = [EpisodeTracker(env, budget, time_budget) for env in envs]
        running = [k for k, env in enumerate(envs) if env.agents]
        while running:
            actions = actor.act(running, [observations[k] for k in running])
            for k, action in zip(running, actions):
                observations[k], rewards, _, _, _ = envs[k].step(action)
                trackers[k].step(rewards)
            running = [k for k in running if envs[k].agents]
        episodes = []
        record = None if policy.env_options is None else policy.env_options.record()
        for k, (tracker, seed) in enumerate(zip(trackers, seeds)):
            episode = tracker.finish(actor.local_minima_per_uav(k))
            episode.update(
                entry=entry["name"], seed=seed, layout_seed=layouts[k], target_slots=policy.target_slots(kwargs)
            )
            if record is not None:
                episode["env_options"] = record
            episodes.append(episode)
        return episodes
    finally:
        for env in envs:
            env.close()


def run_episode(env: Any, policy: Any, seed: int, distance_budget: float = DEFAULT_DISTANCE_BUDGET,
                time_budget: float = DEFAULT_TIME_BUDGET_S) -> dict[str, Any]:  # fmt: skip
    """One episode of a single-world ``policy`` (the package's convention: ``policy(observations)``
    gives ``{agent: action}``, optional ``reset(seed=...)``) in ``env``, one step at a time: the
    reference the side-by-side play is equal to."""
    observations, _ = env.reset(seed=seed)
    reset = getattr(policy, "reset", None)
    if reset is not None:
        reset(seed=seed)
    tracker = EpisodeTracker(env, distance_budget, time_budget)
    while env.agents:
        observations, rewards, _, _, _ = env.step(policy(observations))
        tracker.step(rewards)
    minima = math.nan
    if hasattr(policy, "local_minima_detected"):
        minima = float(np.mean([policy.local_minima_detected(a) for a in env.possible_agents]))
    return tracker.finish(minima)


def _run_job(policy: BoardPolicy, entry: dict[str, Any], seeds: list[int], max_steps: int | None,
             distance_budget: float | None) -> tuple[list[dict[str, Any]], str | None]:  # fmt: skip
    try:
        return play_entry(policy, entry, seeds, max_steps, distance_budget), None
    except Incompatible as exc:
        return [], str(exc)
    except (PolicyError, KeyboardInterrupt):
        raise
    except Exception as exc:  # the policy's own code failed: say where
        raise PolicyError(f"policy {policy.name!r} on entry {entry['name']!r}: {type(exc).__name__}: {exc}") from exc


# Policies opened in a worker process, by (spec, name): each worker opens a policy once.
_OPENED: dict[tuple[str, str], BoardPolicy] = {}


def _worker_job(spec: Any, name: str, *args: Any) -> tuple[list[dict[str, Any]], str | None]:
    key = (repr(spec), name)
    if key not in _OPENED:
        _OPENED[key] = open_policy(spec, name)
    return _run_job(_OPENED[key], *args)


def play(
    policies: list[BoardPolicy],
    suite: Suite,
    max_steps: int | None = None,
    distance_budget: float | None = None,
    workers: int = 1,
    use_ray: bool = False,
    progress: Callable[[int], None] | None = None,
) -> dict[str, Played]:
    """Every policy on every (entry, seed) of ``suite``: per row name, its `Played`.
    ``progress(n)`` is called as each job's ``n`` episodes finish."""
    jobs = [(policy, entry) for policy in policies for entry in suite["entries"]]
    args = [(entry, list(entry["seeds"]), max_steps, distance_budget) for _, entry in jobs]
    if use_ray or workers > 1:
        for policy in policies:
            if policy.spec is None:
                raise PolicyError(
                    f"policy {policy.name!r}: a live {policy.kind} object cannot be sent to other processes; "
                    "pass its checkpoint path, a module:attr or a class, or play it with workers=1"
                )
    outcomes: Iterable[tuple[list[dict[str, Any]], str | None]]
    if use_ray:
        outcomes = _play_on_ray(jobs, args)
    elif workers > 1:
        outcomes = _play_on_processes(jobs, args, workers)
    else:
        outcomes = (_run_job(policy, *a) for (policy, _), a in zip(jobs, args))
    played = {policy.name: Played() for policy in policies}
    for (policy, entry), (episodes, reason) in zip(jobs, outcomes):
        row = played[policy.name]
        row.episodes.extend(episodes)
        if reason is not None:
            row.incompatible[entry["name"]] = reason
        if progress is not None:
            progress(len(entry["seeds"]))
    return played


def _play_on_processes(jobs: list[tuple[BoardPolicy, dict[str, Any]]], args: list[tuple[Any, ...]], workers: int):
    # "spawn": torch's threads and Rayon's pools do not survive a fork; each worker imports anew.
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        futures = [pool.submit(_worker_job, policy.spec, policy.name, *a) for (policy, _), a in zip(jobs, args)]
        try:
            for future in futures:
                yield future.result()
        except BaseException:
            for future in futures:
                future.cancel()
            raise


def _play_on_ray(jobs: list[tuple[BoardPolicy, dict[str, Any]]], args: list[tuple[Any, ...]]):
    try:
        import ray
    except ImportError:
        raise PolicyError("use_ray: needs ray, which is not installed: pip install uav_info_env[rllib]") from None
    if not ray.is_initialized():
        ray.init(include_dashboard=False)
    remote = ray.remote(num_cpus=1)(_worker_job)
    refs = [remote.remote(policy.spec, policy.name, *a) for (policy, _), a in zip(jobs, args)]
    for ref in refs:
        yield ray.get(ref)


def progress_bar(total: int, enabled: bool = True) -> tuple[Callable[[int], None] | None, Callable[[], None]]:
    """A tqdm bar on stderr over ``total`` episodes (``None`` when tqdm is missing or disabled),
    and its close."""
    if not enabled:
        return None, lambda: None
    try:
        from tqdm import tqdm
    except ImportError:
        return None, lambda: None
    bar = tqdm(total=total, unit="episode", file=sys.stderr)
    return bar.update, bar.close
