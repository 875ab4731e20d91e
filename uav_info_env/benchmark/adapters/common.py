"""What the framework adapters share: optional imports named by their extra, one-line reasons,
and the refit of an entry's target slots to a policy's observation width."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from ...train.checkpoint_env import target_slots_fitting
from ..errors import PolicyError
from ..policy import Incompatible

__all__ = ["require", "shape_fit", "why"]


def require(module: str, feature: str, extra: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise PolicyError(
            f"{feature} needs {module}, which is not installed: pip install uav_info_env[{extra}]"
        ) from None


def why(exc: BaseException) -> str:
    """An exception as one line (some frameworks' messages run over several)."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text[:300]}{'...' if len(text) > 300 else ''}"


def shape_fit(shape: tuple[int, ...] | None, agents: int | None = None) -> Callable[[Any], dict[str, Any]]:
    """A fit that refits an entry's target slots to a flat observation ``shape`` (``None``: any
    shape), and refuses an entry of other than ``agents`` UAVs (``None``: any count)."""

    def fit(scenario: Any) -> dict[str, Any]:
        from ...envs.parallel import parallel_env

        env = parallel_env(scenario)
        if agents is not None and len(env.possible_agents) != agents:
            raise Incompatible(f"the policy acts for teams of {agents} UAVs, this entry has {len(env.possible_agents)}")
        own = env.observation_space(env.possible_agents[0]).shape
        if shape is None or own is None or own == shape:
            return {}
        slots = target_slots_fitting(shape, scenario)
        if slots is None:
            raise Incompatible(f"the policy takes observations of shape {shape}, this entry's are {own}")
        return {"observation__target_slots": slots}

    return fit
