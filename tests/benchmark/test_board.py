"""The benchmark end to end on one seed per suite entry with capped step limits (random, greedy,
informative greedy, APF, privileged routing and a freshly trained PPO checkpoint), and its
statistics and episode metrics against hand-computed values."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

import uav_info_env as uie
from uav_info_env import suite as suite_module
from uav_info_env.benchmark import Board, Row, load_suite, metrics, open_policy, policy, report, stats
from uav_info_env.benchmark import board as board_module
from uav_info_env.benchmark.cli import main
from uav_info_env.benchmark.play import run_episode


@pytest.mark.slow
def test_mean_ci_is_the_student_t_interval() -> None:
    # 1..5: mean 3, sd sqrt(2.5); t_{0.975, 4} = 2.776 (tables).
    mean, half = stats.mean_ci([1.0, 2.0, 3.0, 4.0, 5.0])
    assert mean == 3.0
    assert half == pytest.approx(2.776 * math.sqrt(2.5) / math.sqrt(5), rel=2e-4)  # table: 3 decimals
    # Undefined values are left out; one value has no spread: its CI is n/a (NaN), printed so.
    mean, half = stats.mean_ci([2.0, math.nan])
    assert mean == 2.0 and math.isnan(half)
    assert report.cell((2.0, half)) == "2 ± n/a"
    assert all(math.isnan(v) for v in stats.mean_ci([math.nan]))


def test_removed_within_a_budget_is_read_off_the_distance_trace() -> None:
    # (team distance m, entropy removed bits) per step: 3.6 bits at 40 m, 7.2 at 120 m.
    trace = [(0.0, 0.0), (20.0, 0.0), (40.0, 3.6), (90.0, 3.6), (120.0, 7.2), (150.0, 7.2)]
    assert metrics.removed_within(trace, 100.0) == 3.6
    assert metrics.removed_within(trace, 120.0) == 7.2
    assert metrics.removed_within(trace, 10.0) == 0.0
    # A team that stopped at 150 m keeps what it had: 7.2 bits, over the whole budget.
    assert metrics.removed_within(trace, 1000.0) == 7.2


@pytest.mark.slow
def test_paired_differences_match_each_pair_by_entry_and_seed() -> None:
    key = metrics.HEADLINE
    results = {
        "apf": [
            {"entry": "a", "seed": 0, key: 5.0},
            {"entry": "a", "seed": 1, key: 3.0},
            {"entry": "b", "seed": 0, key: 1.0},
        ],
        # Listed in another order; ("b", 0) is a tie, ("a", 1) has APF behind.
        "greedy": [
            {"entry": "b", "seed": 0, key: 1.0},
            {"entry": "a", "seed": 1, key: 4.0},
            {"entry": "a", "seed": 0, key: 2.0},
        ],
    }
    board = Board({"version": "t", "entries": []})
    for name, episodes in results.items():
        board.rows[name] = Row(name, f"built-in {name}", episodes)
    assert set(board.pairs()) == {"greedy - apf"}
    p = board_module.paired_difference(results["apf"], results["greedy"])
    # Differences 3, -1, 0: mean 2/3, variance (49 + 25 + 4) / 9 / 2 = 13/3, t_{0.975, 2} = 4.303.
    assert p["difference"][0] == pytest.approx(2.0 / 3.0)
    assert p["difference"][1] == pytest.approx(4.303 * math.sqrt(13.0 / 3.0) / math.sqrt(3.0), rel=2e-4)
    assert (p["ahead"], p["tied"], p["behind"]) == (1, 1, 1)
    # P(apf > greedy) over two seeds per entry: entry a, 5 and 3 against 2 and 4, wins 3 of 4
    # pairs; entry b, 1 and 2 against 1 and 0.5, wins 3 and ties 1: 3.5 of 4.
    results["apf"].append({"entry": "b", "seed": 1, key: 2.0})
    results["greedy"].append({"entry": "b", "seed": 1, key: 0.5})
    p = board_module.paired_difference(results["apf"], results["greedy"])
    assert p["probability_of_improvement"][0] == pytest.approx((3 / 4 + 3.5 / 4) / 2)


@pytest.mark.slow
def test_the_board_end_to_end_on_one_seed_per_entry(tmp_path: Path, ppo_checkpoint: Path) -> None:
    suite = load_suite()
    entries = [e["name"] for e in suite["entries"]]
    assert {"paper_single", "paper_heterogeneous", "paper_wall"} <= set(entries)

    assert main(["--seeds-per-entry", "1", "--max-steps", "60", *sum((["--policy", p] for p in policy.DEFAULT_POLICIES), []),
                 "--policy", str(ppo_checkpoint), "--out", str(tmp_path), "--no-progress"]) == 0  # fmt: skip

    report = json.loads((tmp_path / "leaderboard.json").read_text())  # strict JSON (no NaN)
    baselines = policy.DEFAULT_POLICIES
    assert set(report["episodes"]) == {*baselines, "ppo:tiny"}
    for name in baselines:
        assert [e["entry"] for e in report["episodes"][name]] == entries
        assert report["rows"][name] == dict(report["rows"][name], source=f"built-in {name}", incompatible={})
    # The checkpoint plays its training scenario as it is, and every other entry with as many
    # target slots as paper_heterogeneous has targets (the only count that fits its shape).
    training_targets = uie.World(uie.load_scenario("paper_heterogeneous")).num_targets
    slots = {e["entry"]: e["target_slots"] for e in report["episodes"]["ppo:tiny"]}
    assert report["rows"]["ppo:tiny"]["incompatible"] == {}
    assert report["rows"]["ppo:tiny"]["source"].startswith("sb3 PPO checkpoint sha256:")
    assert slots == {name: None if name == "paper_heterogeneous" else training_targets for name in entries}

    # paper_single starts from 10 uniform targets over 256 classes: 80 bits.
    apf_single = report["episodes"]["apf_plus"][0]
    assert apf_single["initial_entropy_bits"] == 80.0
    assert apf_single["entropy_removed_pct"] == pytest.approx(100 * apf_single["entropy_removed_bits"] / 80.0)
    # Within the default budget (100 m for its one UAV) it removes at most the episode's entropy.
    budgeted = apf_single["bits_per_100m_budget"]  # bits per 100 m of a 100 m budget
    assert 0 <= budgeted <= apf_single["entropy_removed_bits"] + 1e-12
    # The entropy-vs-distance curve never falls and ends at what the episode removed.
    curve = apf_single["removed_at_distance_bits"]
    assert len(curve) == len(metrics.CURVE_DISTANCES) and curve == sorted(curve)
    assert curve[-1] <= apf_single["entropy_removed_bits"] + 1e-12
    assert report["max_steps_cap"] == 60
    assert report["distance_budget_m_per_uav"] == suite_module.DEFAULT_DISTANCE_BUDGET
    # Every pair of policies, each later one against each earlier one.
    names = [*baselines, "ppo:tiny"]
    assert set(report["paired"]) == {f"{a} - {b}" for i, a in enumerate(names) for b in names[:i]}
    # One seed per entry: a t-interval over the policy's 16 episodes exists; the IQM's
    # stratified bootstrap has one run per entry to resample, so its interval is n/a.
    assert report["summary"]["apf_plus"]["budget_removed_pct"][1] is not None
    iqm, low, high = report["iqm_headline"]["apf_plus"]
    assert iqm is not None and low is None and high is None
    held_out = {e["name"] for e in report["entries"] if e["held_out"]}
    assert held_out and held_out < set(entries)
    assert any(e["sweep"] == "density" for e in report["entries"])

    text = (tmp_path / "LEADERBOARD.md").read_text()
    assert f"7 policies, {7 * len(entries)} episodes on {len(entries)} of the suite's {len(entries)} entries" in text
    assert f"| apf_plus | {len(entries)} ({len(entries)}/{len(entries)} entries) | {iqm:.3g} [n/a] |" in text
    for row in (
        "| random |",
        "| greedy |",
        "| informative_greedy |",
        "| apf_paper |",
        "| apf_plus |",
        "| ppo:tiny |",
        "| paper_wall |",
    ):
        assert row in text
    # The upper bound is its own row, labelled as no policy, and no episode is above it.
    assert "| **upper bound** (by proof, not a policy) |" in text
    assert len(report["upper_bound"]["episodes"]) == len(entries)
    assert report["upper_bound"]["pairs_above_the_bound"] == {name: [] for name in names}
    # No policy's row is labelled an upper bound (privileged routing is not one).
    for name in names:
        label = policy.NOT_FAIR.get(name, name)
        assert f"| {label} | " in text and "upper bound" not in label
    # Per-seed layouts: procedural entries record the generator seed each episode played.
    layouts = {e["entry"]: e["layout_seed"] for e in report["episodes"]["apf_plus"]}
    assert layouts["paper_wall"] is None and layouts["procedural_4uav"] is not None
    assert "n/a" in text  # the per-entry cells over one episode
    assert all(f"| {name} (held-out) |" in text for name in held_out)
    for plot in ("entries.png", "entropy_vs_distance.png", "density.png"):
        assert (tmp_path / plot).stat().st_size > 10_000
    # The exports: one CSV line per episode, one per policy, marl-eval's tree with the same
    # run and step names in every row.
    assert len((tmp_path / "episodes.csv").read_text().splitlines()) == 1 + 7 * len(entries)
    assert len((tmp_path / "summary.csv").read_text().splitlines()) == 1 + 7
    tree = json.loads((tmp_path / "marl_eval.json").read_text())["uav_info_env"]
    assert set(tree) == set(entries)
    runs = {name: sorted(runs) for name, runs in tree["paper_single"].items()}
    assert set(runs) == set(names) and all(r == ["run_0"] for r in runs.values())
    step = tree["paper_single"]["apf_plus"]["run_0"]["step_0"]
    assert step["step_count"] == 0 and step["budget_removed_pct"] == [apf_single["budget_removed_pct"]]
    assert r"\begin{tabular}" in (tmp_path / "leaderboard.tex").read_text()


@pytest.mark.slow
def test_a_partial_run_says_what_it_played_and_draws_no_empty_figure(tmp_path: Path) -> None:
    assert main(["--policy", "greedy", "--entries", "paper_heterogeneous", "--seeds", "0-1", "--max-steps", "30",
                 "--out", str(tmp_path), "--no-progress"]) == 0  # fmt: skip
    text = (tmp_path / "LEADERBOARD.md").read_text()
    assert "1 policy, 2 episodes on 1 of the suite's 16 entries (2 (entry, seed) pairs)" in text
    assert "density" not in text.split("Plots beside this file:")[1].split("\n")[0]
    assert "| density_" not in text  # no sweep table of unplayed levels
    assert not (tmp_path / "density.png").exists() and (tmp_path / "entries.png").exists()
    # An entry one row played and another did not: "not played"; a checkpoint that cannot
    # play an entry: "incompatible", apart.
    board = Board(load_suite())
    board.add(Row("a", "built-in a", [dict(e, entry="paper_single") for e in [_episode(0), _episode(1)]]))
    board.add(
        Row("b", "built-in b", [dict(_episode(0), entry="paper_wall")], {"paper_single": "observations of shape (9,)"})
    )
    board.add(Row("c", "built-in c", [dict(_episode(0), entry="paper_wall")]))
    page = board.markdown()
    single = next(line for line in page.splitlines() if line.startswith("| paper_single |"))
    assert single.split(" | ")[2:4] == ["incompatible", "not played"]


def _episode(seed: int, headline: float = 10.0) -> dict:
    """A board episode of paper_single with every field a board JSON must have."""
    e = {key: 1.0 for key in board_module.NUMBER_FIELDS}
    e.update(entry="paper_single", seed=seed, layout_seed=None, target_slots=None, budget_removed_pct=headline,
             removed_at_distance_bits=[0.0] * len(metrics.CURVE_DISTANCES),
             collisions_by_kind=dict.fromkeys(metrics.COLLISION_KINDS, 0))  # fmt: skip
    return e


def test_per_seed_layouts_draw_a_new_map_from_the_entry_and_the_episode_seed() -> None:
    entry = {
        "name": "p",
        "layout": "per_seed",
        "generate": {
            "num_uavs": 2,
            "num_targets": 3,
            "num_static_obstacles": 4,
            "num_moving_obstacles": 0,
            "workspace_size": [40.0, 40.0, 20.0],
            "seed": 11,
        },
    }
    seeds = [suite_module.layout_seed(entry, s) for s in range(5)]
    assert seeds == [uie.episode_seed(11, s) for s in range(5)] and len(set(seeds)) == 5
    maps = [suite_module.scenario_of(entry, s).to_dict()["targets"][0]["position"] for s in seeds]
    assert len({tuple(m) for m in maps}) == 5
    # The same entry and seed give the same map; a fixed layout has no per-episode seed.
    assert suite_module.scenario_of(entry, seeds[2]).to_dict() == suite_module.scenario_of(entry, seeds[2]).to_dict()
    assert suite_module.layout_seed({"name": "f", "generate": entry["generate"]}, 3) is None


def test_apf_settings_and_their_ablation_steps() -> None:
    paper, plus = uie.policies.APF_SETTINGS["apf_paper"], uie.policies.APF_SETTINGS["apf_plus"]
    assert policy.apf_planner("apf_paper") == paper and policy.apf_planner("apf_plus") == plus
    assert policy.apf_planner("apf_plus-attraction") == dict(plus, attraction_min_value=0.0)
    assert policy.apf_planner("apf_plus-zeroing") == dict(plus, value_zeroing="per_sensor")
    assert policy.apf_planner("apf_paper+escape") == dict(paper, escape_min_value=1.0)
    assert policy.apf_planner("greedy") is None and policy.apf_planner("apf_plus-speed") is None
    with pytest.raises(policy.PolicyError, match="apf_plus-speed"):
        open_policy("apf_plus-speed")
    # apf_plus is the planner's defaults: the scenario's [planner] table unchanged.
    defaults = uie.load_scenario("paper_heterogeneous").to_dict()["planner"]
    assert {k: defaults[k] for k in plus} == plus


def test_area_under_removed_vs_time_holds_the_last_value_to_the_step_limit() -> None:
    # 0 % at the reset, 50 % after step 1, 100 % after step 2, episode over; limit 4 steps:
    # (50 + 100 + 100 + 100) / 4.
    assert metrics.removed_area([0.0, 50.0, 100.0], 4) == 87.5
    # Hovering all episode removes nothing: area 0, whatever the limit.
    assert metrics.removed_area([0.0] * 11, 10) == 0.0
    # The same entropy removed later has the smaller area.
    assert metrics.removed_area([0.0, 0.0, 0.0, 100.0], 3) < metrics.removed_area([0.0, 100.0, 100.0, 100.0], 3)


def test_an_episode_without_readings_scores_the_uniform_prior() -> None:
    """One step of paper_single (no reading: the dwell takes 0.5 s): nothing removed, the true
    class has probability 1/256 under the uniform belief, so the log-loss is 8 bits exactly."""
    env = uie.parallel_env("paper_single", max_steps=1)
    e = run_episode(env, uie.GreedyPolicy(env), seed=0)
    assert e["log_loss_bits"] == pytest.approx(8.0, abs=1e-12)
    assert e["budget_removed_pct"] == 0.0 and e["entropy_auc_pct"] == 0.0 and e["removed_by_t_pct"] == 0.0
    assert math.isnan(e["time_to_half_s"]) and math.isnan(e["distance_to_half_m"])
    assert sum(e["collisions_by_kind"].values()) == 0


def test_collisions_are_counted_by_what_was_hit() -> None:
    moving = {2}
    assert metrics.collision_kind({"with": "obstacle", "index": 2}, moving) == "moving_obstacle"
    assert metrics.collision_kind({"with": "obstacle", "index": 0}, moving) == "fixed_obstacle"
    assert metrics.collision_kind({"with": "uav", "index": 1}, moving) == "uav"
    # A UAV flown straight down hits the ground: one ground collision, nothing else.

    class Down:
        def reset(self, seed=None):
            pass

        def __call__(self, observations):
            return {agent: [0.0, 0.0, -1.0, 0.0] for agent in observations}

    env = uie.parallel_env("paper_single", max_steps=300)
    e = run_episode(env, Down(), seed=0)
    assert e["collisions_by_kind"] == dict.fromkeys(metrics.COLLISION_KINDS, 0) | {"ground": 1}
    assert e["collisions"] == 1.0


def test_an_incompatible_checkpoint_is_refused_with_its_reason(ppo_checkpoint: Path) -> None:
    from uav_info_env.train.sb3 import IncompatibleCheckpointError, PPOPolicy

    with pytest.raises(IncompatibleCheckpointError, match="observations of shape"):
        PPOPolicy(uie.parallel_env("paper_single"), ppo_checkpoint)


def test_target_slots_fitting_finds_the_slot_count_of_a_shape() -> None:
    from uav_info_env.train.sb3 import target_slots_fitting

    for slots in (1, 3, 16):
        env = uie.parallel_env("paper_heterogeneous", observation__target_slots=slots)
        shape = env.observation_space(env.possible_agents[0]).shape
        # Counted independently: the layout's named target slots.
        assert len({f.name.split("]")[0] for f in env.layout if f.name.startswith("targets[")}) == slots
        # paper_single has 10 targets and 1 UAV, but the same per-slot and other slot sizes.
        assert target_slots_fitting(shape, "paper_single") == slots
    assert target_slots_fitting((shape[0] + 1,), "paper_single") is None
    assert target_slots_fitting((2, shape[0]), "paper_single") is None
    # Other obstacle slot counts change the fixed part: no target slot count fits.
    assert target_slots_fitting(shape, "paper_single", observation__obstacle_slots=7) is None


def test_ppo_policy_acts_for_every_live_agent_in_the_action_space(ppo_checkpoint: Path) -> None:
    from uav_info_env.train.sb3 import PPOPolicy

    env = uie.parallel_env("paper_heterogeneous", max_steps=5)
    policy = PPOPolicy(env, ppo_checkpoint)
    observations, _ = env.reset(seed=0)
    policy.reset(seed=0)
    while env.agents:
        actions = policy(observations)
        assert set(actions) == set(env.agents)
        assert all(env.action_space(a).contains(v) for a, v in actions.items())
        # Deterministic: the same observations give the same actions.
        again = policy(observations)
        assert all((again[a] == actions[a]).all() for a in actions)
        observations, *_ = env.step(actions)
