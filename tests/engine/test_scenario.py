"""Scenario loading, validation, overrides and the generator, through the Python API."""

from __future__ import annotations

import math
from importlib import resources

import pytest

import uav_info_env as u

BUILTINS = ["paper_single", "paper_heterogeneous", "paper_wall"]

MINIMAL = """
[[uavs]]
position = [10.0, 10.0, 5.0]
"""


@pytest.mark.parametrize("name", BUILTINS)
def test_builtins_ship_as_package_data_load_and_round_trip(name: str) -> None:
    assert resources.files("uav_info_env").joinpath("scenarios", f"{name}.toml").is_file()
    scenario = u.load_scenario(name)
    assert scenario.name == name
    assert scenario.num_classes == 256
    again = u.Scenario.from_toml(str(scenario))
    assert again == scenario
    # load -> TOML -> load gives the same world: same initial entropy and true classes.
    a, b = u.World(scenario), u.World(again)
    a.reset(3)
    b.reset(3)
    assert a.total_entropy == b.total_entropy
    assert (a.true_classes() == b.true_classes()).all()


def test_builtin_names_match_the_files() -> None:
    assert sorted(u.builtin_names()) == sorted(BUILTINS)


def test_paper_single_has_ten_uniform_targets_worth_80_bits() -> None:
    world = u.World(u.load_scenario("paper_single"))
    assert world.num_targets == 10
    assert world.total_entropy == pytest.approx(10 * math.log2(256))


def test_load_from_a_path(tmp_path) -> None:
    path = tmp_path / "mine.toml"
    path.write_text('name = "mine"\n' + MINIMAL)
    assert u.load_scenario(path).name == "mine"
    assert u.load_scenario(str(path)).num_uavs == 1


def test_overrides_nested_dotted_and_double_underscore() -> None:
    s = u.load_scenario("paper_single", dwell_time=1.25, planner={"eta1": 3.0}, reward__team_share=0.5)
    text = str(s)
    assert "dwell_time = 1.25" in text
    d = s.to_dict()
    assert d["planner"]["eta1"] == 3.0
    assert d["reward"]["team_share"] == 0.5
    # Untouched fields keep the file's values.
    assert d["planner"]["eta2"] == u.load_scenario("paper_single").to_dict()["planner"]["eta2"]


def test_unknown_builtin_is_a_parameter_error() -> None:
    with pytest.raises(u.ParameterError, match="paper_single"):
        u.load_scenario("no_such_scenario")


@pytest.mark.parametrize(
    ("extra", "path"),
    [
        ('sensor = { kind = "gaussian", sigma = -1.0 }', "uavs[0].sensor.sigma"),
        ('sensor = { kind = "gaussian", sigma = 5.0, sigmaa = 1.0 }', "uavs[0].sensor"),
        ('sensor = { kind = "range_limited", lo = 30, hi = 5, sigma = 0.1 }', "uavs[0].sensor."),
        ("bogus_field = 1", "uavs[0]"),
    ],
)
def test_malformed_uav_fields_name_the_path(extra: str, path: str) -> None:
    with pytest.raises(u.ScenarioError) as info:
        u.Scenario.from_toml(MINIMAL + extra + "\n")
    assert str(info.value).startswith(path), str(info.value)


def test_table_rows_must_sum_to_one_and_match_k() -> None:
    text = """
num_classes = 2
[[uavs]]
position = [10.0, 10.0, 5.0]
sensor = { kind = "table", matrix = [[0.9, 0.1], [0.5, 0.4]] }
"""
    with pytest.raises(u.ScenarioError, match=r"^uavs\[0\]\.sensor\.matrix\[1\]"):
        u.Scenario.from_toml(text)
    with pytest.raises(u.ScenarioError, match=r"^uavs\[0\]\.sensor\.matrix"):
        u.Scenario.from_toml(text.replace("num_classes = 2", "num_classes = 3"))


def test_objects_outside_the_workspace_and_prior_mismatch() -> None:
    with pytest.raises(u.ScenarioError, match=r"^targets\[0\]\.position"):
        u.Scenario.from_toml(MINIMAL + "[[targets]]\nposition = [500.0, 10.0, 0.5]\n")
    with pytest.raises(u.ScenarioError, match=r"^obstacles\[0\]\.position"):
        u.Scenario.from_toml(MINIMAL + "[[obstacles]]\nposition = [50.0, 50.0, 40.0]\n")
    with pytest.raises(u.ScenarioError, match=r"^targets\[0\]\.prior"):
        u.Scenario.from_toml(MINIMAL + "[[targets]]\nposition = [20.0, 20.0, 0.5]\nprior = [0.5, 0.5]\n")


def test_unknown_top_level_field_and_bad_override() -> None:
    with pytest.raises(u.ScenarioError, match="dwel"):
        u.Scenario.from_toml("dwel = 1.0\n" + MINIMAL)
    with pytest.raises(u.ScenarioError, match=r"^planner"):
        u.load_scenario("paper_single", planner={"eta_one": 1.0})
    with pytest.raises(u.ScenarioError, match=r"^dwell_time"):
        u.load_scenario("paper_single", dwell_time=-1.0)


def test_generator_is_deterministic_and_collision_free() -> None:
    a = u.generate_scenario(num_uavs=3, num_targets=7, seed=5, precise_fraction=1 / 3)
    b = u.generate_scenario(num_uavs=3, num_targets=7, seed=5, precise_fraction=1 / 3)
    c = u.generate_scenario(num_uavs=3, num_targets=7, seed=6, precise_fraction=1 / 3)
    assert a == b and a != c
    assert (a.num_uavs, a.num_targets, a.num_obstacles) == (3, 7, 24)
    kinds = [uav["sensor"]["kind"] for uav in a.to_dict()["uavs"]]
    assert sorted(kinds) == ["gaussian", "gaussian", "range_limited"]
    # It validates as a file too (validation rejects any object starting in collision).
    assert u.Scenario.from_toml(str(a)) == a
    with pytest.raises(u.ParameterError, match="num_uavs"):
        u.generate_scenario(num_uavs=0)
    with pytest.raises(u.ParameterError, match="unknown field"):
        u.generate_scenario(num_drones=2)


def test_a_scenario_object_takes_overrides_and_lists_replace_whole() -> None:
    base = u.load_scenario("paper_wall")
    one = u.load_scenario(base, uavs=[{"position": [10.0, 10.0, 8.0]}])
    assert one.num_uavs == 1 and base.num_uavs == 2
    assert u.load_scenario(base) is base
    # The replaced UAV gets every default (sensor gaussian sigma = 5, body radius 0.25).
    uav = one.to_dict()["uavs"][0]
    assert uav["sensor"] == {"kind": "gaussian", "sigma": 5.0}
    assert uav["body_radius"] == 0.25


def test_scenarios_pickle_through_their_toml() -> None:
    import pickle

    scenario = u.load_scenario("paper_heterogeneous", dwell_time=0.7)
    assert pickle.loads(pickle.dumps(scenario)) == scenario
