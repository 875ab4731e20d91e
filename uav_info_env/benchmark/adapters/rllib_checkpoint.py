"""RLlib: a checkpoint folder of the new API stack, one module per sensor group."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from ...agents import agent_index, agent_name
from ..errors import PolicyError
from ..policy import BoardPolicy, Incompatible, file_digest, row_policy
from .common import require as _require
from .common import shape_fit as _shape_fit
from .common import why as _why

__all__ = ["rllib_policy"]


def _rllib_env_config(path: Path) -> dict[str, Any]:
    """The ``env_config`` an RLlib checkpoint's algorithm was built with (from its pickled
    config)."""
    import pickle

    try:
        with open(path / "class_and_ctor_args.pkl", "rb") as handle:
            saved = pickle.load(handle)
        config = saved["ctor_args_and_kwargs"][0][0]
        env_config = config["env_config"] if isinstance(config, dict) else config.env_config
    except Exception as exc:
        raise PolicyError(f"policy: {path}: cannot read its algorithm's config ({_why(exc)})") from None
    return dict(env_config or {})


class _ModuleRows:
    """Every live agent's row acted for by its own module (one forward pass per module per
    step); ``module_of(env)`` names each of an env's agents' module."""

    def __init__(self, act_rows: dict[str, Callable[[np.ndarray], np.ndarray]],
                 module_of: Callable[[Any], dict[str, str]], envs: list[Any]) -> None:  # fmt: skip
        self.act_rows, self.envs = act_rows, envs
        self.modules = [module_of(env) for env in envs]

    def reset(self, seeds: list[int]) -> None:
        """Nothing to reset: the modules are memoryless."""

    def act(self, worlds: list[int], observations: list[dict[str, Any]]) -> list[dict[str, Any]]:
        out: list[dict[str, Any]] = [{} for _ in worlds]
        for module, act_rows in self.act_rows.items():
            where = [(i, a) for i, (k, obs) in enumerate(zip(worlds, observations))
                     for a in self.envs[k].agents if a in obs and self.modules[k][a] == module]  # fmt: skip
            if not where:
                continue
            actions = np.asarray(act_rows(np.stack([observations[i][a] for i, a in where])), dtype=np.float32)
            for (i, a), action in zip(where, actions):
                out[i][a] = action
        return out

    def local_minima_per_uav(self, world: int) -> float:
        return float("nan")


def rllib_policy(path: Path, name: str | None, module_id: str | None = None) -> BoardPolicy:
    """An RLlib checkpoint folder (new API stack; see the module doc): its one RLModule, or
    ``module_id``, acts for every UAV; a checkpoint of one module per sensor group acts for
    each UAV with the module of its sensor model. Actions: the module's
    ``forward_inference`` outputs through its inference action distribution, made
    deterministic."""
    _require("ray.rllib", f"policy {path}", "rllib")
    import torch
    from ray.rllib.core.rl_module.rl_module import RLModule

    root = path / "learner_group" / "learner" / "rl_module"
    ids = sorted(c.name for c in root.iterdir() if c.is_dir()) if root.is_dir() else []
    if not ids:
        raise PolicyError(
            f"policy: {path}: not an RLlib checkpoint folder (no learner_group/learner/rl_module/<module id>)"
        )
    if module_id is not None:
        if module_id not in ids:
            raise PolicyError(f"policy: {path}: no RLModule {module_id!r} (it has {', '.join(ids)})")
        ids = [module_id]
    modules = {}
    for mid in ids:
        try:
            modules[mid] = RLModule.from_checkpoint(str(root / mid))
        except Exception as exc:
            raise PolicyError(f"policy: {path}: cannot restore its RLModule {mid!r} ({_why(exc)})") from None

    def rows_of(module: Any) -> Callable[[np.ndarray], np.ndarray]:
        dist_cls = module.get_inference_action_dist_cls()

        def act(rows: np.ndarray) -> np.ndarray:
            with torch.no_grad():
                out = module.forward_inference({"obs": torch.as_tensor(rows, dtype=torch.float32)})
                actions = dist_cls.from_logits(out["action_dist_inputs"]).to_deterministic().sample()
            return np.clip(actions.cpu().numpy().astype(np.float32).reshape(len(rows), 4), -1.0, 1.0)

        return act

    shapes = {getattr(modules[mid].observation_space, "shape", None) for mid in ids}
    # A folder has no one file to hash: its modules' weights identify it.
    digest = "+".join(
        file_digest(root / mid / "module_state.pkl") for mid in ids if (root / mid / "module_state.pkl").is_file()
    )
    source = f"rllib checkpoint sha256:{digest} ({path.name}, module{'s' if len(ids) > 1 else ''} {', '.join(ids)})"
    shape = next(iter(shapes)) if len(shapes) == 1 else None
    if len(ids) == 1:
        policy = row_policy(
            rows_of(modules[ids[0]]), name or f"rllib:{path.name}", source, "rllib", fit=_shape_fit(shape)
        )
        policy.spec = str(path)
        return policy

    # One module per sensor group: which sensor model each module was trained on.
    from ...envs.env_args import resolve_env_args
    from ...train.rllib import _env_kwargs, sensor_groups

    env_config = _rllib_env_config(path)
    groups = sensor_groups(env_config)
    if sorted(groups) != ids:
        raise PolicyError(
            f"policy: {path}: modules {', '.join(ids)} are not the sensor groups of its training env "
            f"({', '.join(sorted(groups))}); choose one module (module_id) to act for every UAV"
        )
    uavs = resolve_env_args(**_env_kwargs(env_config)).scenario.to_dict()["uavs"]
    sensors = [(uavs[agent_index(agents[0])]["sensor"], module) for module, agents in groups.items()]

    def module_of_sensor(sensor: Any) -> str | None:
        return next((module for trained, module in sensors if trained == sensor), None)

    def module_of(env: Any) -> dict[str, str]:
        entry = env.scenario.to_dict()["uavs"]
        return {agent: module_of_sensor(entry[j]["sensor"]) or "" for j, agent in enumerate(env.possible_agents)}

    shape_fit = _shape_fit(shape)

    def fit(scenario: Any) -> dict[str, Any]:
        from ...envs.parallel import parallel_env

        entry = parallel_env(scenario).scenario.to_dict()["uavs"]
        unknown = [j for j, uav in enumerate(entry) if module_of_sensor(uav["sensor"]) is None]
        if unknown:
            raise Incompatible(f"no module of this checkpoint was trained on the sensor of {agent_name(unknown[0])}")
        return shape_fit(scenario)

    acts = {mid: rows_of(modules[mid]) for mid in ids}
    return BoardPolicy(name=name or f"rllib:{path.name}", source=source, kind="rllib", make_actor=lambda envs: _ModuleRows(acts, module_of, envs), fit=fit,
                       spec=str(path))  # fmt: skip
