"""Adapters from the training frameworks' policies to the benchmark's one protocol
(`uav_info_env.benchmark.policy.BoardPolicy`): each opens its policy once and acts for every
live agent of an entry's worlds in one forward pass per step (parameter sharing, deterministic
actions, clipped to the action box [-1, 1]).

- stable-baselines3: a saved model (``.zip``) or a live one. PPO checkpoints of this package
  (``baselines/ppo.py``, ``baselines/imitate.py``) carry the env they were trained in, and are
  refitted to an entry's target count where their observation shape allows
  (``uav_info_env.train.sb3.PPOPolicy``); other algorithms (A2C, SAC, TD3) act through
  ``policy.predict(..., deterministic=True)``. A ``.zip``'s algorithm is read from its JSON
  ``data`` entry (the policy class's module, PPO's ``clip_range``) before anything is loaded.
- torch: a ``torch.nn.Module`` mapping ``(B, obs_size)`` float32 observations to ``(B, 4)``
  actions, live or saved: ``torch.save`` of the whole module, TorchScript (``torch.jit.save``;
  still read by torch releases whose public API dropped it), or a ``torch.export`` program (``torch.export.save`` to a ``.pt2`` file, exported with a
  dynamic batch dimension: the board stacks a varying number of agents). A ``state_dict`` alone
  is refused: it has no network to run.
- TorchRL: a ``TensorDictModule`` (or a sequence, a ``ProbabilisticActor``) as trained on
  ``PettingZooWrapper(uav_info_env.parallel_env(...))``: the wrapper puts the agents in one group
  ``"uav"``, so the module reads ``("uav", "observation")`` of shape ``(worlds, agents,
  obs_size)`` and writes ``("uav", "action")``; a module of flat keys (``"observation"``,
  ``"action"``) gets ``(B, obs_size)`` rows. It runs under ``set_exploration_type(DETERMINISTIC)``
  (a ``ProbabilisticActor`` plays its distribution's deterministic action, e.g. a
  ``TanhNormal``'s tanh of the mean). A multi-agent network of a fixed team
  (``MultiAgentMLP``) plays only entries of its team size. Live or saved with ``torch.save``.
- BenchMARL: an experiment checkpoint (``<experiment>/checkpoints/checkpoint_*.pt``, in its
  experiment folder as BenchMARL wrote it), restored with ``Experiment.reload_from_file`` (which
  reads the experiment's ``config.pkl`` beside the ``checkpoints`` folder); its policy acts as a
  TorchRL module on its group's keys.
- RLlib: a checkpoint folder (``Algorithm.save_to_path``) of the new API stack: the RLModules
  in ``learner_group/learner/rl_module/<module id>``. One module acts for every UAV; several
  are this package's one policy per sensor type (``baselines/rllib_ppo.py --policies
  per-sensor``, modules named by ``uav_info_env.train.rllib.sensor_groups`` of the training env):
  each UAV of an entry is acted for by the module trained on its sensor model (an entry with a
  sensor no module was trained on is incompatible). The checkpoint's ``policy_mapping_fn`` is
  not used: it maps the training env's agent ids, not an entry's. The action is the module's
  inference distribution made deterministic (a diagonal Gaussian's mean: the first half of
  ``action_dist_inputs``, mean then log-std).

Loading a checkpoint runs code from it (pickles, as ``torch.load`` warns): open only
checkpoints you trust. The env record of an SB3 checkpoint is read as JSON, without unpickling
anything. Every checkpoint that cannot be opened (missing, truncated, of another format, a
framework that is not installed) is a one-line `PolicyError` naming the file.
"""

from __future__ import annotations

import json
import zipfile
from pathlib import Path
from typing import Any, Callable

import numpy as np

from ..train.checkpoint_env import target_slots_fitting
from .errors import PolicyError
from .policy import BoardPolicy, Incompatible, _ArrayBatched, _RowBatched, file_digest, python_policy, row_policy

__all__ = [
    "benchmarl_policy",
    "open_checkpoint",
    "open_object",
    "rllib_policy",
    "sb3_checkpoint_policy",
    "sb3_policy",
    "torch_module_policy",
    "torchrl_policy",
]


def _require(module: str, feature: str, extra: str) -> Any:
    import importlib

    try:
        return importlib.import_module(module)
    except ImportError:
        raise PolicyError(f"{feature} needs {module}, which is not installed: pip install uav_info_env[{extra}]") from None


def _why(exc: BaseException) -> str:
    """An exception as one line (some frameworks' messages run over several)."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text[:300]}{'...' if len(text) > 300 else ''}"


def open_checkpoint(path: Path, name: str | None) -> BoardPolicy:
    """The policy saved at ``path`` (see the module doc for the formats): a folder is an RLlib
    checkpoint, a ``.zip`` an SB3 model, a ``.pt2`` a ``torch.export`` program, anything else a
    torch file (TorchScript, a pickled module, a BenchMARL experiment checkpoint)."""
    if path.is_dir():
        return rllib_policy(path, name)
    if path.suffix == ".zip":
        return sb3_checkpoint_policy(path, name)
    torch = _require("torch", f"policy {path}", "train")
    digest = file_digest(path)
    loaded: Any = None
    if path.suffix == ".pt2":
        try:
            loaded = torch.export.load(str(path)).module()
        except Exception as exc:
            raise PolicyError(f"policy: {path}: not a torch.export program ({_why(exc)})") from None
    else:
        try:
            loaded = _load_torchscript(torch, path)
        except Exception:  # not TorchScript: a pickled module or a BenchMARL checkpoint
            try:
                loaded = torch.load(str(path), map_location="cpu", weights_only=False)
            except ModuleNotFoundError as exc:  # the pickle names a class of a package not installed here
                raise PolicyError(f"policy {path} needs {exc.name}, which is not installed") from None
            except Exception as exc:
                raise PolicyError(f"policy: {path}: not a torch checkpoint this benchmark reads ({_why(exc)})") from None
    if isinstance(loaded, dict):
        if _is_benchmarl_state(loaded):
            return benchmarl_policy(path, name)
        keys = ", ".join(map(str, list(loaded)[:5])) + (", ..." if len(loaded) > 5 else "")
        raise PolicyError(
            f"policy: {path}: a dict ({keys}), not a BenchMARL experiment checkpoint; a state_dict has "
            "no network to run: save the module itself (torch.save(module) or torch.jit.save)"
        )
    if not _is_torch_module(loaded):
        raise PolicyError(f"policy: {path}: holds a {type(loaded).__name__}, not a torch module")
    policy = open_object(loaded, name or path.stem)
    policy.source = f"{policy.kind} checkpoint sha256:{digest} ({path.name})"
    policy.spec = str(path)
    return policy


def _load_torchscript(torch: Any, path: Path) -> Any:
    """A TorchScript module (``torch.jit.save``). Releases of torch that dropped TorchScript
    from the public API (``torch.jit.load`` gone) still ship its loader in
    ``torch.jit._serialization``: files saved with earlier releases keep playing."""
    load = getattr(torch.jit, "load", None)
    if load is None:
        from torch.jit import _serialization

        load = _serialization.load
    return load(str(path), map_location="cpu")


def open_object(obj: Any, name: str | None) -> BoardPolicy:
    """The policy of a live object: an SB3 model, a TorchRL module, a torch module, or a policy
    class or factory of the package's convention."""
    if _is_sb3_model(obj):
        return sb3_policy(obj, name or f"{type(obj).__name__.lower()}:model", source=f"live {type(obj).__name__} model")
    if _is_torch_module(obj):
        if _is_tensordict_module(obj):
            return torchrl_policy(obj, name or "torchrl:policy", source=f"TorchRL module {type(obj).__name__}")
        return torch_module_policy(obj, name or "torch:module", source=f"torch module {type(obj).__name__}")
    if callable(obj):
        label = f"{getattr(obj, '__module__', '?')}:{getattr(obj, '__qualname__', type(obj).__name__)}"
        return python_policy(obj, name or getattr(obj, "__name__", "policy"), source=label, spec=obj)
    raise PolicyError(f"policy: {type(obj).__name__} is not a policy class or factory, a model or a module")


def _is_sb3_model(obj: Any) -> bool:
    try:
        from stable_baselines3.common.base_class import BaseAlgorithm
    except ImportError:
        return False
    return isinstance(obj, BaseAlgorithm)


def _is_torch_module(obj: Any) -> bool:
    try:
        import torch
    except ImportError:
        return False
    return isinstance(obj, torch.nn.Module)


# ----------------------------------------------------------------------------- stable-baselines3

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
    from ..train.checkpoint_env import read_env_options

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

    from ..envs.parallel import parallel_env
    from ..train.checkpoint_env import IncompatibleCheckpointError, model_env_options
    from ..train.sb3 import PPOPolicy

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


def _shape_fit(shape: tuple[int, ...] | None, agents: int | None = None) -> Callable[[Any], dict[str, Any]]:
    """A fit that refits an entry's target slots to a flat observation ``shape`` (``None``: any
    shape), and refuses an entry of other than ``agents`` UAVs (``None``: any count)."""

    def fit(scenario: Any) -> dict[str, Any]:
        from ..envs.parallel import parallel_env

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


# ----------------------------------------------------------------------------- torch


def _input_width(module: Any) -> int | None:
    """The input width of ``module``'s first linear layer (TorchScript modules included), if any."""
    for sub in module.modules():
        kind = getattr(sub, "original_name", type(sub).__name__)  # TorchScript keeps the class name there
        weight = getattr(sub, "weight", None)
        if kind == "Linear" and weight is not None and weight.dim() == 2:
            return int(weight.shape[1])
    return None


def torch_module_policy(module: Any, name: str, source: str, obs_size: int | None = None) -> BoardPolicy:
    """A torch module ``(B, obs_size) -> (B, 4)`` (put in eval mode), run without gradients;
    actions clipped to [-1, 1]. ``obs_size``: the observation width it takes (an entry's
    target slots are refitted to it); default: its first linear layer's input width, if any."""
    import torch

    try:
        module.eval()
    except NotImplementedError:  # a torch.export program's module: its mode was fixed at export
        pass
    if obs_size is None:
        obs_size = _input_width(module)

    def act(rows: np.ndarray) -> np.ndarray:
        with torch.no_grad():
            out = module(torch.as_tensor(rows, dtype=torch.float32))
        return np.clip(out.detach().cpu().numpy().astype(np.float32).reshape(len(rows), -1), -1.0, 1.0)

    shape = None if obs_size is None else (obs_size,)
    return row_policy(act, name, source, "torch", fit=_shape_fit(shape))


def _is_tensordict_module(obj: Any) -> bool:
    try:
        from tensordict.nn import TensorDictModuleBase
    except ImportError:
        return False
    return isinstance(obj, TensorDictModuleBase)


def _deterministic() -> Any:
    """TorchRL's exploration type of deterministic actions (``DETERMINISTIC``; ``MODE`` in
    releases before it)."""
    from torchrl.envs.utils import ExplorationType

    return getattr(ExplorationType, "DETERMINISTIC", None) or ExplorationType.MODE


class _GroupModule:
    """A TorchRL module on a group's keys, called with every world's ``(worlds, agents,
    obs_size)`` observations at once (the form ``PettingZooWrapper`` gives it)."""

    def __init__(self, module: Any, group: str) -> None:
        self.module, self.group = module, group

    def act_batch(self, observations: np.ndarray) -> np.ndarray:
        import torch
        from tensordict import TensorDict
        from torchrl.envs.utils import set_exploration_type

        obs = torch.as_tensor(observations, dtype=torch.float32)
        worlds, agents = obs.shape[:2]
        data = TensorDict({self.group: TensorDict({"observation": obs}, batch_size=[worlds, agents])}, batch_size=[worlds])
        with torch.no_grad(), set_exploration_type(_deterministic()):
            out = self.module(data)
        actions = out.get((self.group, "action")).detach().cpu().numpy().astype(np.float32)
        return np.clip(actions.reshape(worlds, agents, 4), -1.0, 1.0)


def _multiagent_net(module: Any) -> Any:
    """``module``'s first TorchRL multi-agent network (one input per agent of a fixed team), if any."""
    try:
        from torchrl.modules.models.multiagent import MultiAgentNetBase
    except ImportError:
        return None
    return next((m for m in module.modules() if isinstance(m, MultiAgentNetBase)), None)


def torchrl_policy(
    module: Any, name: str, source: str, group: str = "uav", obs_size: int | None = None, agents: int | None = None
) -> BoardPolicy:
    """A TorchRL policy module in deterministic exploration mode (see the module doc): on a
    group's keys (``(group, "observation")`` in, ``(group, "action")`` out) it gets every world's
    observations as ``(worlds, agents, obs_size)`` (zeros for finished worlds and collided UAVs,
    whose actions are ignored); on flat keys, ``(B, obs_size)`` rows of the live agents.
    ``obs_size`` (default: a multi-agent network's per-agent input width, else its first
    linear layer's input width) refits an entry's target slots; ``agents`` (default: a
    multi-agent network's ``n_agents``) refuses entries of another team size."""
    import torch
    from tensordict import TensorDict
    from torchrl.envs.utils import set_exploration_type

    in_keys = list(getattr(module, "in_keys", []))
    module.eval()
    net = _multiagent_net(module)
    if net is not None:  # a network of a fixed team size (TorchRL's MultiAgentMLP and the like)
        agents = int(net.n_agents) if agents is None else agents
        width = getattr(net, "n_agent_inputs", None)
        obs_size = int(width) if obs_size is None and width is not None else obs_size
    if obs_size is None:
        obs_size = _input_width(module)
    fit = _shape_fit(None if obs_size is None else (obs_size,), agents)
    if (group, "observation") in in_keys or "observation" not in in_keys:
        grouped = _GroupModule(module, group)
        return BoardPolicy(name=name, source=source, kind="torchrl", fit=fit,
                           make_actor=lambda envs: _ArrayBatched(grouped, envs))  # fmt: skip

    def act(rows: np.ndarray) -> np.ndarray:
        data = TensorDict({"observation": torch.as_tensor(rows, dtype=torch.float32)}, batch_size=[len(rows)])
        with torch.no_grad(), set_exploration_type(_deterministic()):
            out = module(data)
        return np.clip(out.get("action").detach().cpu().numpy().astype(np.float32).reshape(len(rows), 4), -1.0, 1.0)

    return row_policy(act, name, source, "torchrl", fit=fit)


# ----------------------------------------------------------------------------- BenchMARL


def _is_benchmarl_state(state: dict[Any, Any]) -> bool:
    """Whether ``state`` is a BenchMARL ``Experiment.state_dict()`` (its counters under
    ``"state"``, one ``loss_<group>`` per group)."""
    inner = state.get("state")
    return isinstance(inner, dict) and "n_iters_performed" in inner and any(str(k).startswith("loss_") for k in state)


def benchmarl_policy(path: Path, name: str | None) -> BoardPolicy:
    """A BenchMARL experiment checkpoint (``checkpoint_*.pt``), restored with its experiment's
    configuration (``Experiment.reload_from_file``: the experiment's ``config.pkl``, which
    BenchMARL writes two levels up for runs from Python and from its hydra runner alike); its
    policy acts through `torchrl_policy` on the experiment's one group. Restoring builds the
    experiment as BenchMARL does (its env, collector and losses), on the CPU and without
    loggers; it rewrites the experiment folder's ``config.pkl``."""
    _require("benchmarl", f"policy {path}", "benchmarl")
    from benchmarl.experiment import Experiment

    if not (path.resolve().parent.parent / "config.pkl").is_file():
        raise PolicyError(
            f"policy: {path}: a BenchMARL checkpoint without its experiment's config.pkl "
            f"(expected in {path.resolve().parent.parent}): keep the experiment folder as BenchMARL wrote it"
        )
    # Restored to act here: on the CPU, in the checkpoint's own folder (not the save folder of
    # the machine it was trained on), with no loggers (a wandb logger would go online).
    patch: dict[str, Any] = {"sampling_device": "cpu", "train_device": "cpu", "buffer_device": "cpu", "restore_map_location": "cpu",
             "save_folder": None, "loggers": []}  # fmt: skip
    try:
        experiment = Experiment.reload_from_file(str(path), experiment_patch=patch)
    except Exception as exc:
        raise PolicyError(f"policy: {path}: cannot restore the BenchMARL experiment ({_why(exc)})") from None
    groups = list(experiment.group_map)
    if len(groups) != 1:
        raise PolicyError(f"policy: {path}: an experiment of {len(groups)} agent groups ({', '.join(groups)}); the env has one")
    group = groups[0]
    spec = experiment.observation_spec[group, "observation"]
    policy = torchrl_policy(experiment.policy, name or f"benchmarl:{path.parent.parent.name or path.stem}",
                            source=f"benchmarl checkpoint sha256:{file_digest(path)} ({path.name})", group=group,
                            obs_size=int(spec.shape[-1]), agents=len(experiment.group_map[group]))  # fmt: skip
    policy.spec = str(path)
    return policy


# ----------------------------------------------------------------------------- RLlib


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
        raise PolicyError(f"policy: {path}: not an RLlib checkpoint folder (no learner_group/learner/rl_module/<module id>)")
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
    digest = "+".join(file_digest(root / mid / "module_state.pkl") for mid in ids if (root / mid / "module_state.pkl").is_file())
    source = f"rllib checkpoint sha256:{digest} ({path.name}, module{'s' if len(ids) > 1 else ''} {', '.join(ids)})"
    shape = next(iter(shapes)) if len(shapes) == 1 else None
    if len(ids) == 1:
        policy = row_policy(rows_of(modules[ids[0]]), name or f"rllib:{path.name}", source, "rllib", fit=_shape_fit(shape))
        policy.spec = str(path)
        return policy

    # One module per sensor group: which sensor model each module was trained on.
    from ..envs.env_args import resolve_env_args
    from ..train.rllib import _env_kwargs, sensor_groups

    env_config = _rllib_env_config(path)
    groups = sensor_groups(env_config)
    if sorted(groups) != ids:
        raise PolicyError(
            f"policy: {path}: modules {', '.join(ids)} are not the sensor groups of its training env "
            f"({', '.join(sorted(groups))}); choose one module (module_id) to act for every UAV"
        )
    uavs = resolve_env_args(**_env_kwargs(env_config)).scenario.to_dict()["uavs"]
    sensors = [(uavs[int(agents[0].split("_")[1])]["sensor"], module) for module, agents in groups.items()]

    def module_of_sensor(sensor: Any) -> str | None:
        return next((module for trained, module in sensors if trained == sensor), None)

    def module_of(env: Any) -> dict[str, str]:
        entry = env.scenario.to_dict()["uavs"]
        return {agent: module_of_sensor(entry[j]["sensor"]) or "" for j, agent in enumerate(env.possible_agents)}

    shape_fit = _shape_fit(shape)

    def fit(scenario: Any) -> dict[str, Any]:
        from ..envs.parallel import parallel_env

        entry = parallel_env(scenario).scenario.to_dict()["uavs"]
        unknown = [j for j, uav in enumerate(entry) if module_of_sensor(uav["sensor"]) is None]
        if unknown:
            raise Incompatible(f"no module of this checkpoint was trained on the sensor of uav_{unknown[0]}")
        return shape_fit(scenario)

    acts = {mid: rows_of(modules[mid]) for mid in ids}
    return BoardPolicy(name=name or f"rllib:{path.name}", source=source, kind="rllib", make_actor=lambda envs: _ModuleRows(acts, module_of, envs), fit=fit,
                       spec=str(path))  # fmt: skip
