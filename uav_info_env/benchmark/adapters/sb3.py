"""stable-baselines3: a saved model (``.zip``) or a live one."""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any

import numpy as np

from ...train.checkpoint_env import target_slots_fitting
from ..errors import PolicyError
from ..policy import BoardPolicy, Incompatible, _RowBatched, file_digest, row_policy
from .common import require as _require
from .common import shape_fit as _shape_fit
from .common import why as _why

__all__ = ["sb3_checkpoint_policy", "sb3_policy"]


# The algorithm of a saved model, by the module of its policy class (actor-critic policies,
# this package's included, are PPO's when the data has PPO's clip range, else A2C's).
_SB3_BY_POLICY_MODULE = {"stable_baselines3.sac.policies": "SAC", "stable_baselines3.td3.policies": "TD3"}


def _sb3_algorithm(path: Path) -> str:
    """The SB3 algorithm class name of the model saved at ``path``, from its JSON ``data``
    (nothing unpickled)."""
    try:
        with zipfile.ZipFile(path) as archive:
            data = json.loads(archive.read("data"))
        module = data["policy_class"]["__module__"]
    except Exception as exc:
        raise PolicyError(f"policy: {path}: not a stable-baselines3 model ({_why(exc)})") from None
    if module in _SB3_BY_POLICY_MODULE:
        return _SB3_BY_POLICY_MODULE[module]
    return "PPO" if "clip_range" in data else "A2C"


def sb3_checkpoint_policy(path: Path, name: str | None) -> BoardPolicy:
    """A saved SB3 model (``.zip``: PPO, this package's training scripts' checkpoints included,
    A2C, SAC or TD3), loaded on the CPU."""
    sb3 = _require("stable_baselines3", f"policy {path}", "train")
    from ...train.checkpoint_env import read_env_options

    algorithm = _sb3_algorithm(path)
    try:
        options = read_env_options(path)
    except Exception as exc:  # a malformed env record
        raise PolicyError(f"policy: {path}: its env record cannot be read ({_why(exc)})") from None
    digest = file_digest(path)
    try:
        model = getattr(sb3, algorithm).load(str(path), device="cpu")
    except Exception as exc:
        raise PolicyError(f"policy: {path}: not a stable-baselines3 {algorithm} checkpoint ({_why(exc)})") from None
    default = f"ppo:{path.stem}" if algorithm == "PPO" else f"{algorithm.lower()}:{path.stem}"
    policy = sb3_policy(model, name or default, source=f"sb3 {algorithm} checkpoint sha256:{digest} ({path.name})")
    policy.env_options, policy.spec = options or policy.env_options, str(path)
    return policy


def sb3_policy(model: Any, name: str, source: str) -> BoardPolicy:
    """An SB3 model acting deterministically for every live agent (one forward pass per step).
    PPO goes through this package's ``PPOPolicy`` (its env record, entity encoders and
    centralised critics); any other algorithm through its policy's ``predict``."""
    from stable_baselines3 import PPO

    from ...envs.parallel import parallel_env
    from ...train.checkpoint_env import IncompatibleCheckpointError, model_env_options
    from ...train.sb3 import PPOPolicy

    if not isinstance(model, PPO):
        policy_net = model.policy
        policy_net.set_training_mode(False)

        def predict(rows: np.ndarray) -> np.ndarray:
            actions, _ = policy_net.predict(rows, deterministic=True)
            return np.clip(np.asarray(actions, dtype=np.float32).reshape(len(rows), 4), -1.0, 1.0)

        return row_policy(predict, name, source, "sb3", fit=_shape_fit(model.observation_space.shape))

    def attempt(scenario: Any, **kwargs: Any) -> str | None:
        try:
            PPOPolicy(parallel_env(scenario, **kwargs), model)
        except IncompatibleCheckpointError as exc:
            return str(exc)
        return None

    def fit(scenario: Any) -> dict[str, Any]:
        reason = attempt(scenario)
        if reason is None:
            return {}
        slots = target_slots_fitting(model.observation_space.shape or (), scenario)
        if slots is None or attempt(scenario, observation__target_slots=slots) is not None:
            raise Incompatible(reason)
        return {"observation__target_slots": slots}

    def make_actor(envs: list[Any]) -> Any:
        return _RowBatched(PPOPolicy(envs[0], model).act, envs)

    return BoardPolicy(name=name, source=source, kind="sb3", make_actor=make_actor, fit=fit,
                       env_options=model_env_options(model))  # fmt: skip
