"""One protocol for every policy the benchmark plays: `uav_info_env.benchmark.specs.open_policy`
turns a specification (a built-in name, ``module:attr``, a checkpoint file, or a live object)
into a `BoardPolicy`, once; the play loop only ever talks to that.

A `BoardPolicy` carries its row name, where it came from (``source``: a row is one policy), the
env record of a checkpoint (the env it was trained in), and per entry the env it needs
(`BoardPolicy.env_kwargs`) and an `Actor` that acts for all of the entry's worlds at once.

The convention for your own policy (the one of ``uav_info_env.policies``): a class or factory
called with the env (a PettingZoo ``ParallelEnv``), whose instances are called with the
observations ``{agent: obs}`` and return ``{agent: action}`` (each action a ``(4,)`` array in
[-1, 1]); an optional ``reset(seed=None)`` is called at the start of every episode. Such a
policy gets one instance per world. A class whose instances also have
``act_batch(observations)`` is played in its batched form instead: one instance, made with the
first world's env (for its spaces and observation layout), is called once per step with every
world's observations as one ``(worlds, agents, obs_size)`` float32 array and returns
``(worlds, agents, 4)`` actions; rows of finished worlds and collided UAVs are zeros and their
actions are ignored. It must act from the observations alone (it is not told which world is
which); its ``reset(seed=...)``, if any, is called once per entry, with the first world's seed.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from .. import _core
from .. import policies as reference
from .errors import PolicyError

__all__ = [
    "APF_EXTENSIONS",
    "BUILTIN_POLICIES",
    "DEFAULT_POLICIES",
    "Actor",
    "BoardPolicy",
    "Incompatible",
    "LOOKAHEAD",
    "LOOKAHEAD_SETTINGS",
    "NOT_FAIR",
    "PolicyError",
    "apf_planner",
    "LEARNED_SWITCH",
    "learned_switch_policy",
    "lookahead_params",
    "names_learned_switch",
    "names_lookahead",
    "lookahead_policy",
    "python_policy",
    "reference_policy",
    "row_policy",
]

# Labels of policies that are not fair competitors (they know more than the env shows).
NOT_FAIR = {
    "privileged_routing": "privileged_routing (knows all from the start; not a fair competitor)",
    "lookahead_privileged": "lookahead_privileged (given the hidden classes; an upper reference, not a fair competitor)",
}

_REFERENCE: dict[str, Callable[[Any], Any]] = {
    "random": reference.RandomPolicy,
    "greedy": reference.GreedyPolicy,
    "informative_greedy": reference.InformativeGreedyPolicy,
    "apf_paper": reference.APFPolicy,
    "apf_plus": reference.APFPolicy,
    "privileged_routing": reference.PrivilegedRoutingPolicy,
}
DEFAULT_POLICIES = ("random", "greedy", "informative_greedy", "apf_paper", "apf_plus", "privileged_routing")

# The extensions the APF ablation drops from apf_plus (``apf_plus-<ext>``) or adds to apf_paper
# (``apf_paper+<ext>``): each one `[planner]` field.
APF_EXTENSIONS = {"attraction": "attraction_min_value", "escape": "escape_min_value", "zeroing": "value_zeroing"}
# The look-ahead search planner (not played by default: it costs many times the others' CPU).
LOOKAHEAD = "lookahead"
# Named look-ahead settings: their `LookaheadParams` fields. ``lookahead_privileged``'s rollouts
# run on copies of the real world (the true hidden classes): an upper reference, not a fair policy.
LOOKAHEAD_SETTINGS: dict[str, dict[str, Any]] = {"lookahead_privileged": {"privileged": True}}
# The learned switch rule, played from its parameter file: ``learned_switch[params=PATH]``.
LEARNED_SWITCH = "learned_switch"
BUILTIN_POLICIES = (
    DEFAULT_POLICIES
    + tuple(f"{base}{sign}{ext}" for base, sign in (("apf_plus", "-"), ("apf_paper", "+")) for ext in APF_EXTENSIONS)
    + (LOOKAHEAD, *LOOKAHEAD_SETTINGS)
)


def _lookahead_value(value: str) -> int | bool | None:
    """A ``lookahead[...]`` field's value: an integer, ``true`` or ``false`` (None: neither)."""
    if value.isdigit():
        return int(value)
    return {"true": True, "false": False}.get(value)


def apf_planner(name: str) -> dict[str, Any] | None:
    """The `[planner]` overrides of APF setting ``name`` (apf_paper, apf_plus, apf_plus-<ext>,
    apf_paper+<ext>); ``None`` for a policy that is not an APF setting."""
    paper, plus = reference.APF_SETTINGS["apf_paper"], reference.APF_SETTINGS["apf_plus"]
    for base, sign, other, settings in (("apf_plus", "-", paper, plus), ("apf_paper", "+", plus, paper)):
        if name == base:
            return dict(settings)
        if name.startswith(base + sign) and name[len(base) + 1 :] in APF_EXTENSIONS:
            key = APF_EXTENSIONS[name[len(base) + 1 :]]
            return dict(settings, **{key: other[key]})
    return None


class Incompatible(Exception):
    """The policy cannot play this entry (a checkpoint of another observation layout)."""


class Actor(Protocol):
    """Acts for the worlds of one entry, played side by side."""

    def reset(self, seeds: list[int]) -> None:
        """Every world starts an episode (world ``k`` with ``seeds[k]``)."""

    def act(self, worlds: list[int], observations: list[dict[str, Any]]) -> list[dict[str, Any]]:
        """Actions of the running ``worlds`` (indices, ascending) from their observations."""
        ...

    def local_minima_per_uav(self, world: int) -> float:
        """The APF planner's local-minimum detections per UAV in ``world``'s episode (NaN for
        other policies)."""
        ...


class _PerWorld:
    """One instance of a single-world policy per world."""

    def __init__(self, factory: Callable[[Any], Any], envs: list[Any]) -> None:
        self.envs = envs
        self.instances = [factory(env) for env in envs]

    def reset(self, seeds: list[int]) -> None:
        for instance, seed in zip(self.instances, seeds):
            reset = getattr(instance, "reset", None)
            if reset is not None:
                reset(seed=seed)

    def act(self, worlds: list[int], observations: list[dict[str, Any]]) -> list[dict[str, Any]]:
        return [_checked_actions(self.instances[k](obs), k) for k, obs in zip(worlds, observations)]

    def local_minima_per_uav(self, world: int) -> float:
        instance = self.instances[world]
        if not hasattr(instance, "local_minima_detected"):
            return math.nan
        agents = self.envs[world].possible_agents
        return float(np.mean([instance.local_minima_detected(a) for a in agents]))


class _RowBatched:
    """A memoryless policy over stacked agent rows: one call per step for every live agent of
    every running world, in world order then agent order."""

    def __init__(self, act_rows: Callable[[np.ndarray], np.ndarray], envs: list[Any]) -> None:
        self.act_rows, self.envs = act_rows, envs

    def reset(self, seeds: list[int]) -> None:
        """Nothing to reset: the policy is memoryless."""

    def act(self, worlds: list[int], observations: list[dict[str, Any]]) -> list[dict[str, Any]]:
        agents = [[a for a in self.envs[k].agents if a in obs] for k, obs in zip(worlds, observations)]
        rows = [np.stack([obs[a] for a in names]) for names, obs in zip(agents, observations) if names]
        if not rows:
            return [{} for _ in worlds]
        actions = np.asarray(self.act_rows(np.concatenate(rows)), dtype=np.float32)
        total = sum(len(names) for names in agents)
        if actions.shape != (total, 4):
            raise PolicyError(f"policy: expected actions of shape ({total}, 4), got {actions.shape}")
        out, start = [], 0
        for names in agents:
            out.append(dict(zip(names, actions[start : start + len(names)])))
            start += len(names)
        return out

    def local_minima_per_uav(self, world: int) -> float:
        return math.nan


class _ArrayBatched:
    """A user policy's ``act_batch``: every world's observations as one (worlds, agents, obs)
    array, zeros for finished worlds."""

    def __init__(self, instance: Any, envs: list[Any]) -> None:
        self.instance, self.envs = instance, envs
        env = envs[0]
        self.agents = list(env.possible_agents)
        self.size = int(np.prod(env.observation_space(self.agents[0]).shape))

    def reset(self, seeds: list[int]) -> None:
        reset = getattr(self.instance, "reset", None)
        if reset is not None:
            reset(seed=seeds[0])

    def act(self, worlds: list[int], observations: list[dict[str, Any]]) -> list[dict[str, Any]]:
        batch = np.zeros((len(self.envs), len(self.agents), self.size), dtype=np.float32)
        for k, obs in zip(worlds, observations):
            for j, agent in enumerate(self.agents):
                if agent in obs:
                    batch[k, j] = obs[agent]
        actions = np.asarray(self.instance.act_batch(batch), dtype=np.float32)
        if actions.shape != (len(self.envs), len(self.agents), 4):
            raise PolicyError(
                f"policy: act_batch must return ({len(self.envs)}, {len(self.agents)}, 4) actions, got {actions.shape}"
            )
        return [
            _checked_actions({a: actions[k, j] for j, a in enumerate(self.agents) if a in self.envs[k].agents}, k)
            for k in worlds
        ]

    def local_minima_per_uav(self, world: int) -> float:
        return math.nan


def _checked_actions(actions: Any, world: int) -> dict[str, Any]:
    if not isinstance(actions, dict):
        raise PolicyError(f"policy: world {world}: expected a dict {{agent: action}}, got {type(actions).__name__}")
    return actions


@dataclass
class BoardPolicy:
    """A policy opened for the board (`open_policy`).

    ``name`` is its row; ``source`` says what it was opened from and identifies it (two
    different sources may not share a row); ``env_options`` is a checkpoint's record of the env
    it was trained in (``uav_info_env.train.checkpoint_env.EnvOptions``), applied to every entry.
    ``make_actor(envs)`` builds the entry's `Actor`; ``fit(scenario)`` the env keyword
    arguments the policy needs on a scenario (raises `Incompatible`); ``planner`` the APF
    setting's `[planner]` overrides."""

    name: str
    source: str
    kind: str
    make_actor: Callable[[list[Any]], Actor]
    env_options: Any = None
    planner: dict[str, Any] = field(default_factory=dict)
    fit: Callable[[Any], dict[str, Any]] | None = None
    # Picklable description to open it again in another process (None: pickle the object).
    spec: Any = None
    # For a policy that plans against the entry's distance budget (m per UAV): builds the
    # entry's actor given it, in place of ``make_actor``.
    make_budgeted_actor: Callable[[list[Any], float], Actor] | None = None

    def actor(self, envs: list[Any], distance_budget: float) -> Actor:
        """The entry's `Actor` for ``envs``, whose entry has ``distance_budget`` m per UAV."""
        if self.make_budgeted_actor is not None:
            return self.make_budgeted_actor(envs, distance_budget)
        return self.make_actor(envs)

    def scenario(self, scenario: Any) -> Any:
        """``scenario`` with the checkpoint's recorded env options set (as it was trained)."""
        return scenario if self.env_options is None else self.env_options.apply(scenario)

    def env_kwargs(self, scenario: Any) -> dict[str, Any]:
        """``parallel_env`` keyword arguments (besides the scenario and step limit) this policy
        plays ``scenario`` with; raises `Incompatible` when it cannot play it."""
        kwargs = {f"planner__{k}": v for k, v in self.planner.items()}
        if self.fit is not None:
            kwargs.update(self.fit(scenario))
        return kwargs

    def target_slots(self, kwargs: dict[str, Any]) -> int | None:
        """The target slot count ``env_kwargs`` refitted the observations to (None: as is)."""
        value = kwargs.get("observation__target_slots")
        return None if value is None else int(value)


def file_digest(path: Path) -> str:
    """The first 16 hex digits of ``path``'s SHA-256 (a checkpoint's identity on the board)."""
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()[:16]


def reference_policy(text: str, name: str | None = None) -> BoardPolicy:
    """The built-in policy ``text`` (one of `BUILTIN_POLICIES`), one instance per world."""
    base = text if text in _REFERENCE else text.split("-")[0].split("+")[0]
    factory = _REFERENCE[base]
    return BoardPolicy(
        name=name or text,
        source=f"built-in {text}",
        kind="builtin",
        make_actor=lambda envs: _PerWorld(factory, envs),
        planner=apf_planner(text) or {},
        spec=text,
    )


def names_lookahead(text: str) -> bool:
    """Whether ``text`` names the look-ahead planner (`lookahead_params` reads it)."""
    return text == LOOKAHEAD or text in LOOKAHEAD_SETTINGS or text.startswith(LOOKAHEAD + "[")


def lookahead_params(text: str = LOOKAHEAD) -> dict[str, Any]:
    """The `LookaheadParams` fields ``text`` changes: none for ``lookahead``, a named setting of
    `LOOKAHEAD_SETTINGS` (``lookahead_privileged``), or ``lookahead[rollouts=8,candidates=4]``
    with some integer or boolean (``privileged=true``) fields changed, checked by the engine.
    Raises `PolicyError` naming the text and the field at fault."""
    params: dict[str, Any] = dict(LOOKAHEAD_SETTINGS.get(text, {}))
    if text != LOOKAHEAD and text not in LOOKAHEAD_SETTINGS:
        if not (text.startswith(LOOKAHEAD + "[") and text.endswith("]")):
            raise PolicyError(f"policy: {text!r}: expected lookahead or lookahead[field=value,...]")
        for part in filter(None, text[len(LOOKAHEAD) + 1 : -1].split(",")):
            key, eq, value = part.partition("=")
            parsed = _lookahead_value(value.strip())
            if not eq or not key.strip() or parsed is None:
                raise PolicyError(f"policy: {text!r}: {part!r} is not field=integer (or field=true/false)")
            params[key.strip()] = parsed
        try:  # the engine's own checks (field names, ranges), before any episode is played
            _core.GridBaselineTeam(LOOKAHEAD, 1, 0, params)
        except _core.ParameterError as error:
            raise PolicyError(f"policy: {text!r}: {error}") from None
    return params


def lookahead_policy(text: str = LOOKAHEAD, name: str | None = None) -> BoardPolicy:
    """The look-ahead planner of `lookahead_params` ``text``; it plans against each entry's
    distance budget. Raises `PolicyError` on a malformed text."""
    params = lookahead_params(text)

    def make_budgeted_actor(envs: list[Any], distance_budget: float) -> Actor:
        chosen = dict(params, distance_budget=distance_budget)
        return _PerWorld(lambda env: reference.LookaheadPolicy(env, params=chosen), envs)

    return BoardPolicy(
        name=name or text,
        source=f"built-in {text}",
        kind="builtin",
        make_actor=lambda envs: _PerWorld(lambda env: reference.LookaheadPolicy(env, params=params), envs),
        make_budgeted_actor=make_budgeted_actor,
        spec=text,
    )


def names_learned_switch(text: str) -> bool:
    """Whether ``text`` names the learned switch rule (`learned_switch_policy` reads it)."""
    return text == LEARNED_SWITCH or text.startswith(LEARNED_SWITCH + "[")


def learned_switch_policy(text: str, name: str | None = None) -> BoardPolicy:
    """The learned switch rule of ``learned_switch[params=PATH]``, ``PATH`` a JSON file of its
    ``LearnedSwitchParams`` fields (``baselines/learned_switch.py fit`` writes one), optionally
    with its ``margin`` (a number) or ``candidates`` (an integer) changed:
    ``learned_switch[params=PATH,margin=0]``. It counts its budget feature against each entry's
    distance budget. The row's source names the file, its digest and the changes. Raises
    `PolicyError` naming the text and what is at fault."""
    usage = f"policy: {text!r}: expected learned_switch[params=PATH.json] (and ,margin=X or ,candidates=K)"
    if not (text.startswith(LEARNED_SWITCH + "[") and text.endswith("]")):
        raise PolicyError(usage)
    fields: dict[str, str] = {}
    for part in text[len(LEARNED_SWITCH) + 1 : -1].split(","):
        key, eq, value = part.partition("=")
        if not eq or key.strip() not in ("params", "margin", "candidates") or not value.strip():
            raise PolicyError(f"{usage}; got {part!r}")
        fields[key.strip()] = value.strip()
    if "params" not in fields:
        raise PolicyError(usage)
    path = fields.pop("params")
    try:
        params = reference.read_switch_params(path)
        changes = {k: (int(v) if k == "candidates" else float(v)) for k, v in fields.items()}
        params.update(changes)
        _core.GridBaselineTeam(LEARNED_SWITCH, 1, 0, params)  # the engine's checks of the changes
    except ValueError as error:  # ParameterError is a ValueError, as is a number that is not one
        raise PolicyError(f"policy: {text!r}: {error}") from None
    source = f"learned switch rule {path} (sha256 {file_digest(Path(path))})"
    if changes:
        source += " with " + ", ".join(f"{k}={v}" for k, v in changes.items())

    def make_budgeted_actor(envs: list[Any], distance_budget: float) -> Actor:
        chosen = dict(params, distance_budget=distance_budget)
        return _PerWorld(lambda env: reference.LearnedSwitchPolicy(env, params=chosen), envs)

    return BoardPolicy(
        name=name or LEARNED_SWITCH,
        source=source,
        kind="builtin",
        make_actor=lambda envs: _PerWorld(lambda env: reference.LearnedSwitchPolicy(env, params=params), envs),
        make_budgeted_actor=make_budgeted_actor,
        spec=text,
    )


def python_policy(factory: Callable[[Any], Any], name: str, source: str, spec: Any = None) -> BoardPolicy:
    """A policy of the module doc's convention: per world, or batched when its instances have
    ``act_batch``."""

    def make_actor(envs: list[Any]) -> Actor:
        first = factory(envs[0])
        if hasattr(first, "act_batch"):
            return _ArrayBatched(first, envs)
        return _PerWorld(lambda env: first if env is envs[0] else factory(env), envs)

    return BoardPolicy(name=name, source=source, kind="python", make_actor=make_actor, spec=spec)


def row_policy(
    act_rows: Callable[[np.ndarray], np.ndarray], name: str, source: str, kind: str, **fields: Any
) -> BoardPolicy:
    """A memoryless policy over stacked agent observations ``(B, obs_size)`` → ``(B, 4)`` (the
    learned adapters' form)."""
    return BoardPolicy(
        name=name, source=source, kind=kind, make_actor=lambda envs: _RowBatched(act_rows, envs), **fields
    )
