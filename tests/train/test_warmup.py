"""Critic warm-up (uav_info_env.train.warmup): during the warm-up updates the actor's parameters
and its actions are bit-identical while the value head changes and its loss falls; after it the
actor moves. The references are the parameters and actions before training and the value
head's squared error against each update's own returns (read from the rollout buffer before
the update); the normaliser's statistics are held too, and a centralised critic's extractor
keeps learning."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.callbacks import BaseCallback, CallbackList  # noqa: E402

import uav_info_env as uie  # noqa: E402
from uav_info_env.train.entity_layout import EntityLayout  # noqa: E402
from uav_info_env.train.nets import EntityExtractor  # noqa: E402
from uav_info_env.train.normalize import NormalizerUpdate, normalizers  # noqa: E402
from uav_info_env.train.sb3 import LivePPO, UavSb3VecEnv  # noqa: E402
from uav_info_env.train.warmup import CriticWarmup, actor_parameters  # noqa: E402

N_STEPS, WORLDS = 32, 4
PER_ROLLOUT = N_STEPS * WORLDS * 2  # sub-envs: paper_heterogeneous has 2 UAVs


class PerUpdate(BaseCallback):
    """After every update (at the next rollout's start and at the end): the policy's weights,
    its deterministic actions on fixed observations, and the value head's mean squared error
    against the update's own targets (the rollout's returns, flying UAVs' samples) before and
    after the update."""

    def __init__(self, probe: np.ndarray) -> None:
        super().__init__()
        self.probe = probe
        self.records: list[dict] = []
        self.rollout: tuple[np.ndarray, np.ndarray] | None = None

    def _value_error(self) -> float:
        observations, returns = self.rollout
        with torch.no_grad():
            values = self.model.policy.predict_values(torch.as_tensor(observations)).numpy().ravel()
        return float(np.mean((values - returns) ** 2))

    def _on_rollout_end(self) -> None:  # the returns are computed; the update follows
        buffer = self.model.rollout_buffer
        live = buffer.live.reshape(-1)
        self.rollout = (
            buffer.observations.reshape(live.size, -1)[live].copy(),
            buffer.returns.reshape(-1)[live].copy(),
        )
        self.before = self._value_error()

    def _record(self) -> None:
        if self.rollout is not None:
            policy = self.model.policy
            self.records.append({
                "state": copy.deepcopy(policy.state_dict()),
                "actions": policy.predict(self.probe, deterministic=True)[0],
                "value_error": (self.before, self._value_error()),
                "steps": self.model.num_timesteps,
                "learning_rate": policy.optimizer.param_groups[0]["lr"],
            })  # fmt: skip
            self.rollout = None

    def _on_rollout_start(self) -> None:
        self._record()

    def _on_training_end(self) -> None:
        self._record()

    def _on_step(self) -> bool:
        return True


def make_model(normalize: bool = False) -> tuple[LivePPO, np.ndarray]:
    env = UavSb3VecEnv("paper_heterogeneous", WORLDS, seed=5, threads=1, max_steps=200)
    layout = EntityLayout.of_observation(env.env.scenario)
    model = LivePPO(
        "MlpPolicy", env, n_steps=N_STEPS, batch_size=64, n_epochs=4, learning_rate=3e-4, seed=0,
        device="cpu",
        policy_kwargs={"features_extractor_class": EntityExtractor,
                       "features_extractor_kwargs": {"layout": layout, "hidden": 16, "pooling": "attention",
                                                     "normalize": normalize}},
    )  # fmt: skip
    probe = env.reset()
    return model, probe


def run(model: LivePPO, probe: np.ndarray, warmup_steps: int, total: int, extra=()) -> tuple[list[dict], list[dict]]:
    """The updates of a run, split into the warm-up ones (after a rollout ending at or before
    ``warmup_steps`` flying agent-steps) and the rest."""
    recorder = PerUpdate(probe)
    model.learn(total, callback=CallbackList([recorder, CriticWarmup(warmup_steps, learning_rate=1e-3), *extra]))
    records = recorder.records
    return [r for r in records if r["steps"] <= warmup_steps], [r for r in records if r["steps"] > warmup_steps]


def actor_keys(model: LivePPO) -> set[str]:
    ids = {id(p) for p in actor_parameters(model.policy)}
    return {name for name, p in model.policy.named_parameters() if id(p) in ids}


def test_actor_parameters_are_what_moves_the_actor() -> None:
    model, _ = make_model()
    names = {n.split(".")[0] for n in actor_keys(model)}
    # The entity encoder is shared with the critic (SB3's default): it is the actor's.
    assert model.policy.share_features_extractor
    assert names == {"features_extractor", "mlp_extractor", "action_net", "log_std"}
    assert not any(n.startswith("mlp_extractor.value_net") for n in actor_keys(model))
    rest = {n for n, _ in model.policy.named_parameters()} - actor_keys(model)
    assert rest and all(n.startswith(("value_net", "mlp_extractor.value_net")) for n in rest)


def test_a_centralised_critic_keeps_its_own_extractor_learning() -> None:
    """CentralisedCriticPolicy does not share its extractor: the actor's is frozen, the critic's
    (over the global state) is not."""
    from uav_info_env.train.nets import CentralisedCriticPolicy

    env = UavSb3VecEnv("paper_heterogeneous", 2, seed=5, threads=1, max_steps=50, critic_state=True)
    layout = EntityLayout.of_observation(env.env.scenario)
    model = LivePPO(CentralisedCriticPolicy, env, n_steps=8, batch_size=16, device="cpu", policy_kwargs={
        "features_extractor_kwargs": {"layout": layout, "hidden": 8, "state_layout": env.state_layout}})  # fmt: skip
    policy = model.policy
    assert not policy.share_features_extractor
    frozen = {id(p) for p in actor_parameters(policy)}
    assert {id(p) for p in policy.pi_features_extractor.parameters()} <= frozen
    assert not frozen & {id(p) for p in policy.vf_features_extractor.parameters()}
    assert not frozen & {id(p) for p in policy.value_net.parameters()}


def test_warmup_trains_the_critic_only_then_the_actor() -> None:
    model, probe = make_model()
    before = copy.deepcopy(model.policy.state_dict())
    actions_before = model.policy.predict(probe, deterministic=True)[0]
    warm, after = run(model, probe, warmup_steps=3 * PER_ROLLOUT - 1, total=4 * PER_ROLLOUT)
    assert len(warm) == 3 and after
    actor = actor_keys(model)
    for record in warm:
        for name in actor:
            assert torch.equal(record["state"][name], before[name]), name
        np.testing.assert_array_equal(record["actions"], actions_before)
    for name in ("value_net.weight", "mlp_extractor.value_net.0.weight"):
        assert not torch.equal(warm[0]["state"][name], before[name])
        assert not torch.equal(warm[2]["state"][name], warm[1]["state"][name])
    assert [r["learning_rate"] for r in warm] == [1e-3] * 3 and after[0]["learning_rate"] == 3e-4
    # Each warm-up update fits the critic to the frozen policy's returns.
    for record in warm:
        error_before, error_after = record["value_error"]
        assert error_after < error_before, record["value_error"]
    # After the warm-up the actor moves, and gradients reach it again.
    moved = [name for name in actor if not torch.equal(after[0]["state"][name], before[name])]
    assert (
        "action_net.weight" in moved and "log_std" in moved and any(n.startswith("features_extractor") for n in moved)
    )
    assert not np.array_equal(after[0]["actions"], actions_before)
    assert all(p.requires_grad for p in model.policy.parameters())


def test_no_warmup_moves_the_actor_from_the_first_update() -> None:
    model, probe = make_model()
    before = copy.deepcopy(model.policy.state_dict())
    warm, after = run(model, probe, warmup_steps=0, total=PER_ROLLOUT)
    assert not warm
    assert not torch.equal(after[0]["state"]["action_net.weight"], before["action_net.weight"])


def test_warmup_holds_the_normaliser_statistics() -> None:
    model, probe = make_model(normalize=True)
    steps = 2 * PER_ROLLOUT - 1
    update = NormalizerUpdate(hold_until=steps)
    warm, after = run(model, probe, warmup_steps=steps, total=3 * PER_ROLLOUT, extra=[update])
    assert len(warm) == 2 and after
    (normalizer,) = normalizers(model.policy)
    buffers = [k for k in warm[0]["state"] if k.startswith("features_extractor") and "normalizer" in k]
    assert buffers and normalizer.statistics("own")[0] > 0  # the first reset's statistics
    for name in buffers:  # held through the warm-up
        assert torch.equal(warm[1]["state"][name], warm[0]["state"][name]), name
    np.testing.assert_array_equal(warm[1]["actions"], warm[0]["actions"])
    # A rollout after the warm-up's last update commits what was counted meanwhile.
    changed = [n for n in buffers if not torch.equal(model.policy.state_dict()[n], warm[0]["state"][n])]
    assert changed


@pytest.mark.parametrize("steps", [-1, 1.5, True, "10", None])
def test_bad_warmup_steps_are_refused_naming_the_field(steps) -> None:
    with pytest.raises(uie.ParameterError, match="critic_warmup_steps"):
        CriticWarmup(steps)


@pytest.mark.parametrize("rate", [0.0, -1e-3, float("nan"), float("inf"), "1e-3", True, 10**400])
def test_bad_warmup_learning_rates_are_refused_naming_the_field(rate) -> None:
    with pytest.raises(uie.ParameterError, match="critic_warmup_learning_rate"):
        CriticWarmup(10, learning_rate=rate)


@pytest.mark.slow
def test_ppo_script_warms_the_critic_of_an_initialised_policy_up(tmp_path) -> None:
    """ppo.py --init-from with a warm-up of the whole first run: the evaluation at step 0 and the
    one after the warm-up updates are the same episodes (the actor did not move), updates.csv
    marks those updates frozen at the warm-up step size, and a second run without the warm-up
    moves the actor."""
    import csv

    from baseline_scripts import load_baseline

    script = load_baseline("ppo")
    common = ["--scenario", "paper_heterogeneous", "--policy", "entity", "--entity-hidden", "16", "--num-worlds", "2",
              "--n-steps", "64", "--batch-size", "64", "--n-epochs", "2", "--max-steps", "60", "--eval-every", "256",
              "--eval-seeds", "1", "--no-progress", "--dead-uav-samples", "include"]  # fmt: skip
    script.main([*common, "--total-timesteps", "256", "--out", str(tmp_path / "a")])
    source = tmp_path / "a" / "model.zip"
    for name, warmup in (("warm", "512"), ("cold", "0")):
        script.main([*common, "--total-timesteps", "512", "--init-from", str(source), "--critic-warmup-steps", warmup,
                     "--critic-warmup-learning-rate", "1e-3", "--learning-rate", "1e-3", "--out", str(tmp_path / name)])  # fmt: skip
    rows = {}
    for name in ("warm", "cold"):
        with open(tmp_path / name / "eval.csv", newline="") as f:
            rows[name] = [(int(r["agent_steps"]), float(r["ppo_entropy_removed_bits"])) for r in csv.DictReader(f)]
    assert [s for s, _ in rows["warm"]] == [0, 256, 512]
    assert len({bits for _, bits in rows["warm"]}) == 1  # the same episodes throughout
    with open(tmp_path / "warm" / "updates.csv", newline="") as f:
        updates = list(csv.DictReader(f))
    assert [(u["agent_steps"], u["actor_frozen"], float(u["learning_rate"])) for u in updates] == [
        ("256", "1", 1e-3), ("512", "1", 1e-3)]  # fmt: skip
    assert all(float(u["approx_kl"]) == 0.0 for u in updates)
    from stable_baselines3 import PPO

    start = PPO.load(source, device="cpu").policy.state_dict()
    warm = PPO.load(tmp_path / "warm" / "model.zip", device="cpu").policy.state_dict()
    cold = PPO.load(tmp_path / "cold" / "model.zip", device="cpu").policy.state_dict()
    assert torch.equal(warm["action_net.weight"], start["action_net.weight"])
    assert not torch.equal(warm["value_net.weight"], start["value_net.weight"])
    assert not torch.equal(cold["action_net.weight"], start["action_net.weight"])


@pytest.mark.parametrize(
    "argv, config, flag",
    [
        (["--critic-warmup-steps", "-1"], "", "--critic-warmup-steps"),
        (["--critic-warmup-steps", "1e5"], "", "--critic-warmup-steps"),
        ([], "critic_warmup_steps = 1.5\n", "--critic-warmup-steps"),
        ([], "critic_warmup_steps = true\n", "--critic-warmup-steps"),
        (["--critic-warmup-learning-rate", "0"], "", "--critic-warmup-learning-rate"),
        (["--critic-warmup-learning-rate", "nan"], "", "--critic-warmup-learning-rate"),
        ([], 'critic_warmup_learning_rate = "fast"\n', "--critic-warmup-learning-rate"),
    ],
)
def test_ppo_script_refuses_bad_warmup_flags_naming_them(tmp_path, capsys, argv, config, flag) -> None:
    from baseline_scripts import load_baseline

    path = tmp_path / "run.toml"
    path.write_text(config)
    with pytest.raises(SystemExit):
        load_baseline("ppo").parse_args(["--config", str(path), *argv])
    assert flag in capsys.readouterr().err
