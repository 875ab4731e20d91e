"""The KL anchor (uav_info_env.train.anchor.AnchoredPPO): one update with the anchor moves the
weights by exactly the step of the anchor's gradient more than the same update without it (plain
SGD, no clipping), the gradient taken from the closed-form KL of two diagonal Gaussians on the
rollout's observations; the critic warm-up's frozen actor stays frozen; checkpoints load as PPO's
and hold no reference policy; ppo.py refuses an anchor without --init-from."""

from __future__ import annotations

import copy
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
import torch

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402

from uav_info_env.train.anchor import AnchoredPPO, check_anchor_coef  # noqa: E402
from uav_info_env.train.sb3 import UavSb3VecEnv  # noqa: E402
from uav_info_env.train.warmup import CriticWarmup, actor_parameters  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
N_STEPS, WORLDS, LR, COEF = 16, 2, 0.01, 10.0


def make_model() -> AnchoredPPO:
    env = UavSb3VecEnv("paper_heterogeneous", WORLDS, seed=5, threads=1, max_steps=50)
    return AnchoredPPO(
        "MlpPolicy", env, n_steps=N_STEPS, batch_size=N_STEPS * WORLDS * 2, n_epochs=1, learning_rate=LR,
        max_grad_norm=1e9, seed=0, device="cpu",
        policy_kwargs={"net_arch": [16], "optimizer_class": torch.optim.SGD, "optimizer_kwargs": {}},
    )  # fmt: skip


def shifted_reference(model: AnchoredPPO) -> torch.nn.Module:
    """The model's policy with its action means and sd moved: a reference it is not equal to."""
    reference = copy.deepcopy(model.policy)
    with torch.no_grad():
        reference.action_net.bias.add_(0.5)
        reference.log_std.add_(0.3)
    return reference


def closed_form_kl(policy: torch.nn.Module, reference: torch.nn.Module, obs: torch.Tensor) -> torch.Tensor:
    """Mean over ``obs`` of KL(reference || policy), diagonal Gaussians, summed over dimensions."""
    p, q = reference.get_distribution(obs).distribution, policy.get_distribution(obs).distribution
    mu_p, sd_p, mu_q, sd_q = p.mean.detach(), p.stddev.detach(), q.mean, q.stddev
    per_dim = torch.log(sd_q / sd_p) + (sd_p**2 + (mu_p - mu_q) ** 2) / (2 * sd_q**2) - 0.5
    return per_dim.sum(dim=-1).mean()


def test_the_anchor_adds_its_gradient_step_to_the_update() -> None:
    # Each built (seeded) right before its run: the same rollout from the same weights.
    plain = make_model()
    start = copy.deepcopy(plain.policy)
    reference = shifted_reference(plain)
    plain.learn(N_STEPS * WORLDS * 2)
    anchored = make_model()
    anchored.set_anchor(reference, COEF)
    anchored.learn(N_STEPS * WORLDS * 2)
    # The rollout both updates trained on (the same seeds, the same starting weights).
    buffer = anchored.rollout_buffer
    live = buffer.live.reshape(-1)
    obs = torch.as_tensor(buffer.observations.reshape(live.size, -1)[live])
    assert np.array_equal(obs.numpy(), plain.rollout_buffer.observations.reshape(live.size, -1)[live])
    kl = closed_form_kl(start, reference, obs)
    assert kl.item() > 0.1
    kl.backward()
    moved = 0
    for (name, p_plain), p_anchor, p_start in zip(
        plain.policy.named_parameters(), anchored.policy.parameters(), start.parameters(), strict=True
    ):
        expected = -LR * COEF * (p_start.grad if p_start.grad is not None else torch.zeros_like(p_start))
        np.testing.assert_allclose((p_anchor - p_plain).detach().numpy(), expected.numpy(), atol=2e-5, err_msg=name)
        moved += int(expected.abs().max() > 1e-3)
    assert moved >= 3  # the actor's layers and log-std, not the value head


def test_no_reference_or_weight_zero_trains_as_live_ppo() -> None:
    plain = make_model()
    plain.learn(N_STEPS * WORLDS * 2)
    zero = make_model()
    zero.set_anchor(shifted_reference(zero), 0.0)
    zero.learn(N_STEPS * WORLDS * 2)
    for a, b in zip(plain.policy.state_dict().values(), zero.policy.state_dict().values(), strict=True):
        assert torch.equal(a, b)


def test_a_frozen_actor_gets_no_anchor_gradient() -> None:
    model = make_model()
    model.set_anchor(shifted_reference(model), COEF)
    before = [p.detach().clone() for p in actor_parameters(model.policy)]
    model.learn(N_STEPS * WORLDS * 2, callback=CriticWarmup(10_000))
    for a, b in zip(before, actor_parameters(model.policy), strict=True):
        assert torch.equal(a, b)


def test_checkpoint_loads_as_ppo_without_the_reference(tmp_path: Path) -> None:
    model = make_model()
    model.set_anchor(shifted_reference(model), COEF)
    model.learn(N_STEPS * WORLDS * 2)
    model.save(tmp_path / "m.zip")
    with zipfile.ZipFile(tmp_path / "m.zip") as archive:
        data = archive.read("data").decode()
    assert "_anchor_policy" not in data and "anchor_coef" not in data
    loaded = PPO.load(tmp_path / "m.zip", device="cpu")
    for a, b in zip(model.policy.state_dict().values(), loaded.policy.state_dict().values(), strict=True):
        assert torch.equal(a, b)


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), True, "1"])
def test_bad_weights_are_refused(bad: object) -> None:
    with pytest.raises(ValueError, match="anchor_kl"):
        check_anchor_coef(bad)


@pytest.mark.parametrize("flag", [["--anchor-kl", "1"], ["--init-log-std", "-2"]])
def test_ppo_script_refuses_an_anchor_or_sd_without_init_from(flag: list[str], tmp_path: Path) -> None:
    done = subprocess.run(
        [sys.executable, "-m", "baselines.ppo", *flag, "--out", str(tmp_path / "o")],
        cwd=ROOT, capture_output=True, text=True, check=False,
    )  # fmt: skip
    assert done.returncode == 2 and "needs --init-from" in done.stderr
