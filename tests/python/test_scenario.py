"""vibrobed.Scenario: loading, round trips, set/unset, check, and ScenarioError on every
kind of bad input with the CLI's message and its key, value and rule."""
import json

import pytest

import vibrobed
from conftest import SMALL_BED, SOURCE, cli


def fig5():
    return vibrobed.Scenario.load(SOURCE / "examples" / "fig5_n50_f40_alpha10.toml")


def test_round_trips_give_the_same_scenario():
    s = fig5()
    assert vibrobed.Scenario.from_toml(s.to_toml(), s.base_dir) == s
    assert vibrobed.Scenario.from_dict(s.to_dict(), s.base_dir) == s
    # The resolved scenario (every default filled) is the same run too.
    assert vibrobed.Scenario.from_dict(s.resolved()) == s
    assert s.resolved()["drive"]["frequency"] == 40.0
    assert s.engine == "md"
    # Dotted keys in a dict mean the same as nested tables.
    flat = vibrobed.Scenario.from_dict({"particles.count": 20, "particles.diameter": 1e-3,
                                        "box.width": 8e-3, "drive.frequency": 50.0,
                                        "drive.acceleration": 8.0, "contact.restitution": 0.9,
                                        "contact.contact_time": 5e-5, "seed": 3,
                                        "run": {"transient_cycles": 5, "measure_cycles": 12,
                                                "samples_per_cycle": 4}})
    assert flat == vibrobed.Scenario.from_toml(SMALL_BED)


def test_values_that_are_no_scenario_values_are_scenario_errors():
    s = fig5()
    for seed in (2 ** 64, 2 ** 63, -2 ** 63 - 1):
        with pytest.raises(vibrobed.ScenarioError) as info:
            s.set("seed", seed)
        assert info.value.key == "seed"
    assert s.set("seed", 2 ** 63 - 1).get("seed") == 2 ** 63 - 1
    # Comparing with something else is not an error.
    assert (s == 5) is False and s != "x"


def test_set_changes_the_scenario_as_the_cli_set_does(tmp_path):
    s = fig5()
    assert s.set("drive.acceleration", 20) is s
    assert s.get("drive.acceleration") == 20
    assert s.check()["alpha"] == pytest.approx(20.0, rel=1e-12)
    # The acceleration as given, not recomputed from the derived amplitude
    # (which gives 4.999999999999999 for 5).
    assert fig5().set("drive.acceleration", 5).check()["alpha"] == 5.0
    cli_check = json.loads(cli("check", SOURCE / "examples" / "fig5_n50_f40_alpha10.toml",
                               "--set", "drive.acceleration=20", "--json").stdout)
    assert s.check() == cli_check["derived"]
    assert s.resolved() == cli_check["scenario"]
    # Several keys at once; None removes one (the drive takes any two of three).
    s.set({"drive.acceleration": None, "drive.amplitude": 2e-3})
    assert s.get("drive.acceleration") is None
    assert s.resolved()["drive"]["amplitude"] == 2e-3
    assert s.unset("md.timestep") is True
    assert s.unset("md.timestep") is False
    c = s.copy()
    c.set("seed", 7)
    assert s.get("seed") == 1 and c.get("seed") == 7


def test_check_returns_the_derived_parameters_with_rows():
    d = fig5().check()
    assert d["contact_time"] == 7e-5
    assert d["timestep"] < 7e-5 / 40
    assert d["h_cm0"] == pytest.approx(1.799e-3, rel=1e-3)  # Eq. 14 for N = 50, L = 13 d0
    rows = fig5().derived_table()
    assert {r["name"] for r in rows} == set(d)
    assert all(r["symbol"] and r["unit"] for r in rows)


# (override, key the error must name) as in the CLI's own test.
BAD = [
    ("particles.shape", "cube", "particles.shape"),          # unknown key
    ("particles.count", "many", "particles.count"),          # wrong type
    ("particles.diameter", -1e-3, "particles.diameter"),     # out of range
    ("contact.restitution", 1.5, "contact.restitution"),
    ("box.width", 0.5e-3, "box.width"),                      # narrower than one bead
    ("md.timestep", 1e-5, "md.timestep"),                    # dt >= t_c/10
    ("drive.amplitude", 1e-3, "drive.acceleration"),         # all three drive keys
    ("contact.wall_restitution", 0, "contact.wall_restitution"),
]


def toml_value(v):
    return json.dumps(v) if isinstance(v, str) else repr(v)


@pytest.mark.parametrize("key,value,named", BAD)
def test_every_bad_value_raises_scenario_error_with_the_key(tmp_path, key, value, named):
    (tmp_path / "bed.toml").write_text(SMALL_BED)
    s = vibrobed.Scenario.load(tmp_path / "bed.toml")
    before = s.to_toml()
    with pytest.raises(vibrobed.ScenarioError) as info:
        s.set(key, value)
    e = info.value
    assert isinstance(e, ValueError)
    assert s.to_toml() == before, "a failed set leaves the scenario unchanged"
    r = cli("check", tmp_path / "bed.toml", "--set", f"{key}={toml_value(value)}", check=False)
    assert r.returncode == 2
    assert str(e) == r.stderr.strip().removeprefix("error: "), "the same message as the CLI"
    assert e.rule and e.rule in str(e)
    assert e.value is None or e.value in str(e)


@pytest.mark.parametrize("key,value,named", BAD)
def test_every_bad_value_names_its_key(tmp_path, key, value, named):
    s = vibrobed.Scenario.from_toml(SMALL_BED)
    with pytest.raises(vibrobed.ScenarioError) as info:
        s.set(key, value)
    assert info.value.key == named


def test_errors_without_a_single_key(tmp_path):
    with pytest.raises(vibrobed.ScenarioError) as info:
        vibrobed.Scenario.load(tmp_path / "missing.toml")
    assert info.value.key is None and info.value.value is None
    assert "cannot be read" in info.value.rule
    with pytest.raises(vibrobed.ScenarioError) as info:
        vibrobed.Scenario.from_toml("[particles\ncount = 3\n")
    assert "line 1" in str(info.value) and info.value.key is None
    # Beads that do not fit under a lid: found by check(), which builds the initial state.
    s = vibrobed.Scenario.from_toml(SMALL_BED)
    s.set({"box.top": "wall", "box.height": 3e-3, "particles.count": 200})
    with pytest.raises(vibrobed.ScenarioError) as info:
        s.check()
    assert "particles.count" in str(info.value)
    with pytest.raises(TypeError):
        s.set("seed", object())
