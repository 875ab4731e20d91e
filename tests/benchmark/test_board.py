"""baselines/leaderboard.py end to end on one seed per suite entry with capped step limits
(random, greedy, informative greedy, APF, oracle and a freshly trained PPO checkpoint), and its
statistics against hand-computed values."""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

import uav_info_env as uie
from baseline_scripts import load_baseline


def test_mean_ci_is_the_student_t_interval() -> None:
    lb = load_baseline("leaderboard")
    # 1..5: mean 3, sd sqrt(2.5); t_{0.975, 4} = 2.776 (tables).
    mean, half = lb.mean_ci([1.0, 2.0, 3.0, 4.0, 5.0])
    assert mean == 3.0
    assert half == pytest.approx(2.776 * math.sqrt(2.5) / math.sqrt(5), rel=2e-4)  # table: 3 decimals
    # Undefined values are left out; one value has no spread: its CI is n/a (NaN), printed so.
    mean, half = lb.mean_ci([2.0, math.nan])
    assert mean == 2.0 and math.isnan(half)
    assert lb.cell((2.0, half)) == "2 ± n/a"
    assert all(math.isnan(v) for v in lb.mean_ci([math.nan]))


def test_removed_within_a_budget_is_read_off_the_distance_trace() -> None:
    lb = load_baseline("leaderboard")
    # (team distance m, entropy removed bits) per step: 3.6 bits at 40 m, 7.2 at 120 m.
    trace = [(0.0, 0.0), (20.0, 0.0), (40.0, 3.6), (90.0, 3.6), (120.0, 7.2), (150.0, 7.2)]
    assert lb.removed_within(trace, 100.0) == 3.6
    assert lb.removed_within(trace, 120.0) == 7.2
    assert lb.removed_within(trace, 10.0) == 0.0
    # A team that stopped at 150 m keeps what it had: 7.2 bits, over the whole budget.
    assert lb.removed_within(trace, 1000.0) == 7.2


def test_paired_differences_match_each_pair_by_entry_and_seed() -> None:
    lb = load_baseline("leaderboard")
    key = lb.HEADLINE
    results = {
        "apf": [{"entry": "a", "seed": 0, key: 5.0}, {"entry": "a", "seed": 1, key: 3.0}, {"entry": "b", "seed": 0, key: 1.0}],
        # Listed in another order; ("b", 0) is a tie, ("a", 1) has APF behind.
        "greedy": [{"entry": "b", "seed": 0, key: 1.0}, {"entry": "a", "seed": 1, key: 4.0}, {"entry": "a", "seed": 0, key: 2.0}],
    }
    paired = lb.all_pairs(results)
    assert set(paired) == {"greedy - apf"}
    p = lb.paired_difference(results, "apf", "greedy")
    # Differences 3, -1, 0: mean 2/3, variance (49 + 25 + 4) / 9 / 2 = 13/3, t_{0.975, 2} = 4.303.
    assert p["difference"][0] == pytest.approx(2.0 / 3.0)
    assert p["difference"][1] == pytest.approx(4.303 * math.sqrt(13.0 / 3.0) / math.sqrt(3.0), rel=2e-4)
    assert (p["ahead"], p["tied"], p["behind"]) == (1, 1, 1)
    # P(apf > greedy) over two seeds per entry: entry a, 5 and 3 against 2 and 4, wins 3 of 4
    # pairs; entry b, 1 and 2 against 1 and 0.5, wins 3 and ties 1: 3.5 of 4.
    results["apf"].append({"entry": "b", "seed": 1, key: 2.0})
    results["greedy"].append({"entry": "b", "seed": 1, key: 0.5})
    p = lb.paired_difference(results, "apf", "greedy")
    assert p["probability_of_improvement"][0] == pytest.approx((3 / 4 + 3.5 / 4) / 2)


def test_leaderboard_end_to_end_on_one_seed_per_entry(tmp_path: Path, ppo_checkpoint: Path) -> None:
    lb = load_baseline("leaderboard")
    suite = lb.load_suite(lb.DEFAULT_SUITE)
    entries = [e["name"] for e in suite["entries"]]
    assert {"paper_single", "paper_heterogeneous", "paper_wall"} <= set(entries)

    lb.main(["--seeds-per-entry", "1", "--max-steps", "60", "--ppo", str(ppo_checkpoint), "--out", str(tmp_path)])

    report = json.loads((tmp_path / "leaderboard.json").read_text())  # strict JSON (no NaN)
    baselines = ("random", "greedy", "informative_greedy", "apf_paper", "apf_plus", "privileged_routing")
    assert set(report["episodes"]) == {*baselines, "ppo:tiny"}
    for name in baselines:
        assert [e["entry"] for e in report["episodes"][name]] == entries
        assert report["skipped"][name] == {}
    # The checkpoint plays its training scenario as it is, and every other entry with as many
    # target slots as paper_heterogeneous has targets (the only count that fits its shape).
    training_targets = uie.World(uie.load_scenario("paper_heterogeneous")).num_targets
    slots = {e["entry"]: e["target_slots"] for e in report["episodes"]["ppo:tiny"]}
    assert report["skipped"]["ppo:tiny"] == {}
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
    assert len(curve) == len(lb.CURVE_DISTANCES) and curve == sorted(curve)
    assert curve[-1] <= apf_single["entropy_removed_bits"] + 1e-12
    assert report["max_steps_cap"] == 60
    assert report["distance_budget_m_per_uav"] == lb.DEFAULT_DISTANCE_BUDGET
    # Every pair of policies, each later one against each earlier one.
    names = [*baselines, "ppo:tiny"]
    assert set(report["paired"]) == {f"{a} - {b}" for i, a in enumerate(names) for b in names[:i]}
    # One seed per entry: the per-policy CIs exist (several entries), the per-entry ones do not.
    assert all(half is not None for _, half in report["summary"]["apf_plus"].values() if _ is not None)
    held_out = {e["name"] for e in report["entries"] if e["held_out"]}
    assert held_out and held_out < set(entries)
    assert any(e["sweep"] == "density" for e in report["entries"])

    text = (tmp_path / "LEADERBOARD.md").read_text()
    for row in ("| random |", "| greedy |", "| informative_greedy |", "| apf_paper |", "| apf_plus |", "| ppo:tiny |", "| paper_wall |"):
        assert row in text
    # The upper bound is its own row, labelled as no policy, and no episode is above it.
    assert "| **upper bound** (by proof, not a policy) |" in text
    assert len(report["upper_bound"]["episodes"]) == len(entries)
    assert report["upper_bound"]["pairs_above_the_bound"] == {name: [] for name in names}
    # No policy's row is labelled an upper bound (privileged routing is not one).
    for name in names:
        label = lb.NOT_FAIR.get(name, name)
        assert f"| {label} | " in text and "upper bound" not in label
    # Per-seed layouts: procedural entries record the generator seed each episode played.
    layouts = {e["entry"]: e["layout_seed"] for e in report["episodes"]["apf_plus"]}
    assert layouts["paper_wall"] is None and layouts["procedural_4uav"] is not None
    assert "n/a" in text  # the per-entry cells over one episode
    assert all(f"| {name} (held-out) |" in text for name in held_out)
    for plot in ("entries.png", "entropy_vs_distance.png", "density.png"):
        assert (tmp_path / plot).stat().st_size > 10_000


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


def test_per_seed_layouts_draw_a_new_map_from_the_entry_and_the_episode_seed() -> None:
    lb = load_baseline("leaderboard")
    entry = {"name": "p", "layout": "per_seed", "generate": {"num_uavs": 2, "num_targets": 3, "num_static_obstacles": 4, "num_moving_obstacles": 0, "workspace_size": [40.0, 40.0, 20.0], "seed": 11}}
    seeds = [lb.layout_seed(entry, s) for s in range(5)]
    assert seeds == [uie.episode_seed(11, s) for s in range(5)] and len(set(seeds)) == 5
    maps = [lb.scenario_of(entry, s).to_dict()["targets"][0]["position"] for s in seeds]
    assert len({tuple(m) for m in maps}) == 5
    # The same entry and seed give the same map; a fixed layout has no per-episode seed.
    assert lb.scenario_of(entry, seeds[2]).to_dict() == lb.scenario_of(entry, seeds[2]).to_dict()
    assert lb.layout_seed({"name": "f", "generate": entry["generate"]}, 3) is None
    with pytest.raises(uie.ScenarioError, match="p.layout"):
        lb.layout_seed(dict(entry, layout="per_episode"), 0)
    with pytest.raises(uie.ScenarioError, match="q.layout"):
        lb.layout_seed({"name": "q", "layout": "per_seed", "scenario": "paper_wall"}, 0)


def test_apf_settings_and_their_ablation_steps() -> None:
    lb = load_baseline("leaderboard")
    paper, plus = uie.policies.APF_SETTINGS["apf_paper"], uie.policies.APF_SETTINGS["apf_plus"]
    assert lb.apf_planner("apf_paper") == paper and lb.apf_planner("apf_plus") == plus
    assert lb.apf_planner("apf_plus-attraction") == dict(plus, attraction_min_value=0.0)
    assert lb.apf_planner("apf_plus-zeroing") == dict(plus, value_zeroing="per_sensor")
    assert lb.apf_planner("apf_paper+escape") == dict(paper, escape_min_value=1.0)
    assert lb.apf_planner("greedy") is None
    with pytest.raises(ValueError, match="speed"):
        lb.apf_planner("apf_plus-speed")
    # apf_plus is the planner's defaults: the scenario's [planner] table unchanged.
    defaults = uie.load_scenario("paper_heterogeneous").to_dict()["planner"]
    assert {k: defaults[k] for k in plus} == plus


def test_area_under_removed_vs_time_holds_the_last_value_to_the_step_limit() -> None:
    lb = load_baseline("leaderboard")
    # 0 % at the reset, 50 % after step 1, 100 % after step 2, episode over; limit 4 steps:
    # (50 + 100 + 100 + 100) / 4.
    assert lb.removed_area([0.0, 50.0, 100.0], 4) == 87.5
    # Hovering all episode removes nothing: area 0, whatever the limit.
    assert lb.removed_area([0.0] * 11, 10) == 0.0
    # The same entropy removed later has the smaller area.
    assert lb.removed_area([0.0, 0.0, 0.0, 100.0], 3) < lb.removed_area([0.0, 100.0, 100.0, 100.0], 3)


def test_an_episode_without_readings_scores_the_uniform_prior() -> None:
    """One step of paper_single (no reading: the dwell takes 0.5 s): nothing removed, the true
    class has probability 1/256 under the uniform belief, so the log-loss is 8 bits exactly."""
    lb = load_baseline("leaderboard")
    env = uie.parallel_env("paper_single", max_steps=1)
    e = lb.run_episode(env, uie.GreedyPolicy(env), seed=0)
    assert e["log_loss_bits"] == pytest.approx(8.0, abs=1e-12)
    assert e["budget_removed_pct"] == 0.0 and e["entropy_auc_pct"] == 0.0 and e["removed_by_t_pct"] == 0.0
    assert math.isnan(e["time_to_half_s"]) and math.isnan(e["distance_to_half_m"])
    assert sum(e["collisions_by_kind"].values()) == 0


def test_collisions_are_counted_by_what_was_hit() -> None:
    lb = load_baseline("leaderboard")
    moving = {2}
    assert lb.collision_kind({"with": "obstacle", "index": 2}, moving) == "moving_obstacle"
    assert lb.collision_kind({"with": "obstacle", "index": 0}, moving) == "fixed_obstacle"
    assert lb.collision_kind({"with": "uav", "index": 1}, moving) == "uav"
    # A UAV flown straight down hits the ground: one ground collision, nothing else.

    class Down:
        def reset(self, seed=None):
            pass

        def __call__(self, observations):
            return {agent: [0.0, 0.0, -1.0, 0.0] for agent in observations}

    env = uie.parallel_env("paper_single", max_steps=300)
    e = lb.run_episode(env, Down(), seed=0)
    assert e["collisions_by_kind"] == dict.fromkeys(lb.COLLISION_KINDS, 0) | {"ground": 1}
    assert e["collisions"] == 1.0


def test_a_run_of_some_policies_and_entries_merges_into_an_existing_leaderboard(tmp_path: Path) -> None:
    lb = load_baseline("leaderboard")
    cap = ["--max-steps", "40", "--no-plots"]
    lb.main(["--policies", "random", "--entries", "paper_single", "--seeds", "0-1", *cap, "--out", str(tmp_path / "a")])
    first = json.loads((tmp_path / "a" / "leaderboard.json").read_text())
    assert [(e["entry"], e["seed"]) for e in first["episodes"]["random"]] == [("paper_single", 0), ("paper_single", 1)]
    # An episode the merge must replace (same policy, entry and seed), marked.
    first["episodes"]["random"][1]["budget_removed_pct"] = 999.0
    (tmp_path / "a" / "leaderboard.json").write_text(json.dumps(first))

    # A new policy on a new entry, and random's seed 1 again, merged into that file in place.
    old = str(tmp_path / "a" / "leaderboard.json")
    lb.main(["--policies", "greedy", "--entries", "paper_single,procedural_2uav", "--seeds", "0", *cap, "--merge", old, "--out", str(tmp_path / "a")])
    lb.main(["--policies", "random", "--entries", "paper_single", "--seeds", "1", *cap, "--merge", old, "--out", str(tmp_path / "a")])
    merged = json.loads((tmp_path / "a" / "leaderboard.json").read_text())
    assert [(e["entry"], e["seed"]) for e in merged["episodes"]["random"]] == [("paper_single", 0), ("paper_single", 1)]
    assert [(e["entry"], e["seed"]) for e in merged["episodes"]["greedy"]] == [("paper_single", 0), ("procedural_2uav", 0)]
    assert 999.0 not in [e["budget_removed_pct"] for e in merged["episodes"]["random"]]
    # Summary, pairs and bound recomputed over every episode: as one run of the same policies,
    # entries and seeds gives them.
    lb.main(["--policies", "random", "--entries", "paper_single", "--seeds", "0-1", *cap, "--out", str(tmp_path / "r")])
    lb.main(["--policies", "greedy", "--entries", "paper_single,procedural_2uav", "--seeds", "0", *cap, "--out", str(tmp_path / "g")])
    whole = {
        name: json.loads((tmp_path / d / "leaderboard.json").read_text())["summary"][name] for name, d in (("random", "r"), ("greedy", "g"))
    }
    assert merged["summary"] == whole
    assert set(merged["paired"]) == {"greedy - random"}
    pair = merged["paired"]["greedy - random"]
    assert pair["ahead"] + pair["tied"] + pair["behind"] == 1  # the one (entry, seed) both played
    assert [(b["entry"], b["seed"]) for b in merged["upper_bound"]["episodes"]] == [
        ("paper_single", 0), ("paper_single", 1), ("procedural_2uav", 0)
    ]  # fmt: skip

    # A leaderboard with an entry the suite does not have, or another step cap, is refused.
    first["episodes"]["random"][0]["entry"] = "gone"
    (tmp_path / "bad.json").write_text(json.dumps(first))
    with pytest.raises(ValueError, match="'gone'"):
        lb.main(["--policies", "random", "--entries", "paper_single", "--seeds", "0", *cap, "--merge", str(tmp_path / "bad.json"), "--out", str(tmp_path / "b")])
    with pytest.raises(ValueError, match="max_steps"):
        lb.main(["--policies", "random", "--entries", "paper_single", "--seeds", "0", "--max-steps", "30", "--merge", old, "--out", str(tmp_path / "b")])
    with pytest.raises(SystemExit):
        lb.main(["--entries", "nope", "--out", str(tmp_path / "b")])
