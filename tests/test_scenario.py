"""Scenarios through the API: presets, Table 1, variants, validation, TOML round trips."""
from __future__ import annotations

import dataclasses
import math
import sys

import pytest

import quadsmc
from quadsmc import Scenario, ScenarioError, load_scenario, preset_names
from quadsmc.params import Disturbances
from quadsmc.scenario import parse_overrides, scenario_to_toml

from conftest import write_toml

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

LOOPS = ("y", "x", "phi", "theta")
CHANNEL_OMEGAS = {"x": 40.0, "y": 45.0, "z": 30.0, "theta": 30.0, "phi": 35.0, "psi": 45.0}


@pytest.fixture(scope="module")
def paper():
    return load_scenario("paper")


@pytest.fixture(scope="module")
def nominal():
    return load_scenario("paper-nominal")


# --------------------------------------------------------------------------- presets

def test_preset_names():
    assert preset_names() == ["crazyflie-circle", "crazyflie-figure8", "crazyflie-hover-wind",
                              "hummingbird-circle", "hummingbird-figure8-wind",
                              "hummingbird-lissajous", "hummingbird-minsnap", "paper",
                              "paper-crazyflie", "paper-dryden", "paper-gust",
                              "paper-hummingbird", "paper-nominal"]


@pytest.mark.parametrize("name", ["paper", "paper-dryden", "paper-gust", "paper-nominal"])
def test_load_each_preset(name):
    sc = load_scenario(name)
    assert isinstance(sc, Scenario)
    assert sc.name == name
    assert sc.description


def test_paper_is_table_1(paper):
    # altitude and yaw, eqs. (3)-(4)
    assert (paper.altitude.k_z1, paper.altitude.k_z2) == (1.0, 1.0)
    assert paper.yaw.k_psi == 1.0
    # FTSMC gains
    f = paper.ftsmc
    assert (f.k_y, f.k_x) == (1.0, 1.0)
    assert (f.k_1x, f.k_1y) == (2.5, 2.5)
    for axis in ("x", "y"):
        for i in (2, 3, 4):
            assert getattr(f, f"k_{i}{axis}") == 1.0, (i, axis)
        assert getattr(f, f"alpha_{axis}") == 1.5
        assert getattr(f, f"gamma_{axis}") == 0.5
    assert f.beta_y == 0.35
    assert f.beta_x == 0.5
    # NTSMC: eta = 1 on every loop
    for loop in LOOPS:
        assert getattr(paper.ntsmc, f"eta_{loop}") == 1.0, loop
    # initial conditions
    i = paper.initial
    assert (i.x, i.y, i.z) == (1.0, 1.0, 0.1)
    assert (i.theta, i.phi, i.psi) == (0.1, 0.1, 0.1)
    assert (i.x_dot, i.y_dot, i.z_dot) == (0.1, 0.1, 0.1)
    assert (i.theta_dot, i.phi_dot, i.psi_dot) == (0.0, 0.0, 0.0)
    assert i.vector() == [1.0, 1.0, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0]
    # set-points
    r = paper.reference
    assert (r.x_d, r.y_d, r.z_d, r.psi_d) == (6.0, 6.0, 4.0, 0.0)
    # disturbances Gamma = sin(omega t)
    for channel, omega in CHANNEL_OMEGAS.items():
        s = getattr(paper.disturbance, channel)
        assert (s.amplitude, s.omega, s.phase) == (1.0, omega, 0.0), channel
    assert set(CHANNEL_OMEGAS) == set(Disturbances.CHANNELS)


def test_paper_choices_where_table_1_is_silent(paper):
    """The documented defaults: corrected readings, p/q = 5/3, l_g a bound of 1."""
    assert (paper.plant.m, paper.plant.g) == (1.0, 9.81)
    assert paper.ftsmc.reaching_linear_term == "s"
    assert paper.ftsmc.disturbance == "unknown"
    assert paper.ftsmc.pitch_law == "corrected"
    assert paper.ftsmc.x_sign == "model"
    assert paper.yaw.law == "corrected"
    for loop in LOOPS:
        assert getattr(paper.ntsmc, f"p_{loop}") == 5.0
        assert getattr(paper.ntsmc, f"q_{loop}") == 3.0
        assert getattr(paper.ntsmc, f"l_g{loop}") == 1.0
    assert paper.ntsmc.l_g_mode == "bound"
    assert (paper.sim.duration, paper.sim.control_rate_hz, paper.sim.substeps) == (30.0, 1000.0, 1)
    assert isinstance(paper.sim.substeps, int)


def test_paper_equals_the_dataclass_defaults(paper):
    """The defaults are the paper; the controller's model resolves to the plant's m and g, the
    SE(3) attitude gains to the vehicle preset's (RotorPy's for the Crazyflie), and so does the
    PID's time scale; the super-twisting bounds to the paper plant's (its gains, 0, are derived
    from them)."""
    import dataclasses
    from quadsmc.params import Model, Pid, Se3, Sta
    from quadsmc.vehicles import VEHICLES, px4_time_scale
    sta = dataclasses.replace(Sta(), L_position=0.5, L_attitude=50.0)
    assert paper == Scenario(name="paper", description=paper.description,
                             model=Model(m=paper.plant.m, g=paper.plant.g),
                             se3=dataclasses.replace(Se3(), kp_attitude=310.0, kd_attitude=57.0),
                             pid=Pid(time_scale=px4_time_scale(VEHICLES["crazyflie"])), sta=sta)


def test_model_follows_the_plant_at_load_and_stays_nominal_after():
    heavy = load_scenario("paper", {"plant.m": 2.0})
    assert heavy.model.m == 2.0                      # designed for the vehicle it flies
    varied = load_scenario(load_scenario("paper"), {"plant.m": 2.0})
    assert varied.plant.m == 2.0 and varied.model.m == 1.0   # a variation of the true plant


def test_paper_nominal(paper, nominal):
    for channel in Disturbances.CHANNELS:
        s = getattr(nominal.disturbance, channel)
        assert s.amplitude == 0.0, channel
        assert s.omega == CHANNEL_OMEGAS[channel]
    assert nominal.replace(name=paper.name, description=paper.description,
                           disturbance=paper.disturbance) == paper
    assert nominal != paper.replace(name=nominal.name, description=nominal.description)


# --------------------------------------------------------------------------- variants

LITERAL_FTSMC = {"reaching_linear_term": "position", "disturbance": "printed",
                 "pitch_law": "printed", "x_sign": "printed"}


def test_ftsmc_literal_variant(paper):
    sc = load_scenario("paper", {"ftsmc.variant": "literal"})
    for key, value in LITERAL_FTSMC.items():
        assert getattr(sc.ftsmc, key) == value, key
    # gains and everything else untouched
    assert dataclasses.replace(sc.ftsmc, **{k: getattr(paper.ftsmc, k) for k in LITERAL_FTSMC}) \
        == paper.ftsmc
    assert sc.replace(ftsmc=paper.ftsmc) == paper


def test_ntsmc_literal_variant(paper):
    sc = load_scenario("paper", {"ntsmc.variant": "literal"})
    for loop in LOOPS:
        assert getattr(sc.ntsmc, f"p_{loop}") == 2.0, loop
        assert getattr(sc.ntsmc, f"q_{loop}") == 1.0, loop
        assert getattr(sc.ntsmc, f"eta_{loop}") == 1.0, loop
        assert getattr(sc.ntsmc, f"beta_{loop}") == getattr(paper.ntsmc, f"beta_{loop}")
    assert sc.ntsmc.l_g_mode == "disturbance"
    assert sc.replace(ntsmc=paper.ntsmc) == paper


def test_variant_then_explicit_key_wins():
    sc = load_scenario("paper", {"ftsmc.variant": "literal", "ftsmc.x_sign": "model"})
    assert sc.ftsmc.x_sign == "model"
    assert sc.ftsmc.pitch_law == "printed"


def test_variant_over_scenario_object(paper):
    """Overrides on a Scenario object (as reproduce.py does) apply the variant too."""
    literal = load_scenario(paper, {"ftsmc.variant": "literal", "ntsmc.variant": "literal"})
    assert literal.ftsmc.x_sign == "printed"
    assert literal.ntsmc.p_x == 2.0
    back = load_scenario(literal, {"ftsmc.variant": "corrected", "ntsmc.variant": "corrected"})
    assert back == paper


def test_variant_in_toml_file(tmp_path, paper):
    path = write_toml(tmp_path / "lit.toml", 'base = "paper"\n[ftsmc]\nvariant = "literal"\n'
                      '[ntsmc]\nvariant = "literal"\n')
    sc = load_scenario(str(path))
    for key, value in LITERAL_FTSMC.items():
        assert getattr(sc.ftsmc, key) == value
    assert (sc.ntsmc.p_phi, sc.ntsmc.q_phi, sc.ntsmc.l_g_mode) == (2.0, 1.0, "disturbance")


# --------------------------------------------------------------------------- frozen

def test_dataclasses_are_frozen(paper):
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.name = "other"
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.plant.m = 2.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.ftsmc.k_1y = 3.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        paper.disturbance.x.amplitude = 0.0
    assert load_scenario("paper").plant.m == 1.0


def test_overrides_do_not_mutate_the_preset(paper):
    changed = load_scenario("paper", {"ftsmc.k_1y": 3, "plant.m": 2})
    assert changed.ftsmc.k_1y == 3.0 and changed.plant.m == 2.0
    assert isinstance(changed.ftsmc.k_1y, float)
    assert load_scenario("paper") == paper


# --------------------------------------------------------------------------- validation

INVALID = [
    # (overrides, text the message must contain)
    ({"ftsmc.k_9y": 1}, ["k_9y", "unknown"]),
    ({"plantx.m": 1}, ["plantx", "unknown"]),
    ({"plant.m": "heavy"}, ["plant.m", "'heavy'"]),
    ({"plant.m": True}, ["plant.m", "True"]),
    ({"ftsmc.pitch_law": 3}, ["ftsmc.pitch_law", "3"]),
    ({"plant.m": math.nan}, ["plant.m", "nan"]),
    ({"plant.m": math.inf}, ["plant.m", "inf"]),
    ({"plant.m": -1.0}, ["plant.m", "-1.0", "> 0"]),
    ({"plant.m": 0}, ["plant.m", "> 0"]),
    ({"ftsmc.alpha_y": 0.5}, ["ftsmc.alpha_y", "0.5", "> 1"]),
    ({"ftsmc.gamma_y": 1.0}, ["ftsmc.gamma_y", "1.0", "< 1"]),
    ({"initial.theta": 2.0}, ["initial.theta", "2.0"]),
    ({"initial.phi": math.pi / 2}, ["initial.phi"]),
    ({"sim.substeps": 0}, ["sim.substeps", "0", ">= 1"]),
    ({"sim.substeps": 2.5}, ["sim.substeps", "2.5", "integer"]),
    ({"sim.duration": 0.0}, ["sim.duration"]),
    ({"sim.duration": 1e-5}, ["sim.duration", "control period"]),
    ({"ntsmc.p_y": 1.0}, ["ntsmc.p_y", "1.0", "p/q"]),
    ({"ntsmc.p_x": 3.0, "ntsmc.q_x": 3.0}, ["ntsmc.p_x", "3.0"]),
    ({"ntsmc.p_phi": 7.0}, ["ntsmc.p_phi", "7.0"]),
    ({"ntsmc.q_theta": 1.0, "ntsmc.p_theta": 2.5}, ["ntsmc.p_theta", "2.5"]),
    ({"ftsmc.pitch_law": "bogus"}, ["ftsmc.pitch_law", "'bogus'", "'corrected'"]),
    ({"ftsmc.variant": "bogus"}, ["ftsmc.variant", "'bogus'", "'literal'"]),
    ({"disturbance.z.omega": -1.0}, ["disturbance.z.omega", "-1.0"]),
    ({"plant.m.x": 1}, ["plant.m"]),
    ({"name": 3}, ["name", "3", "string"]),
]


@pytest.mark.parametrize("overrides,words", INVALID, ids=[repr(c[0]) for c in INVALID])
def test_invalid_values_raise_naming_the_key(overrides, words):
    with pytest.raises(ScenarioError) as info:
        load_scenario("paper", overrides)
    message = str(info.value)
    assert "\n" not in message
    for word in words:
        assert word in message, (word, message)


def test_scenario_error_is_a_value_error():
    assert issubclass(ScenarioError, ValueError)
    assert quadsmc.ScenarioError is ScenarioError


def test_ntsmc_pq_boundaries_accepted():
    sc = load_scenario("paper", {"ntsmc.p_y": 2.0, "ntsmc.q_y": 1.0})  # p/q = 2 is allowed
    assert sc.ntsmc.p_y / sc.ntsmc.q_y == 2.0
    sc = load_scenario("paper", {"ntsmc.p_y": 1.01, "ntsmc.q_y": 1.0})
    assert sc.ntsmc.p_y == 1.01


@pytest.mark.parametrize("text,expected", [
    ('[plant]\nm = "heavy"\n', "plant.m"),
    ('base = "paper"\n[ftsmc]\nk_9y = 1\n', "k_9y"),
    ('[initial]\ntheta = 1.6\n', "initial.theta"),
    ('[sim]\nsubsteps = 0\n', "sim.substeps"),
    ('plant = 3\n', "plant"),
    ('base = 7\n', "base"),
    ('[plant\n', "line 1"),
])
def test_invalid_toml_files(tmp_path, text, expected):
    path = write_toml(tmp_path / "bad.toml", text)
    with pytest.raises(ScenarioError) as info:
        load_scenario(str(path))
    assert expected in str(info.value)


def test_circular_base(tmp_path):
    a = tmp_path / "a.toml"
    b = tmp_path / "b.toml"
    write_toml(a, f'base = "{b}"\n')
    write_toml(b, f'base = "{a}"\n')
    with pytest.raises(ScenarioError, match="circular"):
        load_scenario(str(a))


def test_missing_file_and_unknown_preset(tmp_path):
    with pytest.raises(ScenarioError, match="does not exist"):
        load_scenario(str(tmp_path / "missing.toml"))
    with pytest.raises(ScenarioError, match="preset"):
        load_scenario("no-such-preset")


def test_parse_overrides():
    got = parse_overrides(["ftsmc.k_1y=3", "plant.m = 1.5", "ftsmc.pitch_law=printed",
                           'name="x y"', "plant.m=nan", "sim.substeps=2"])
    assert got["ftsmc.k_1y"] == 3 and got["sim.substeps"] == 2
    assert got["ftsmc.pitch_law"] == "printed"
    assert got["name"] == "x y"
    assert math.isnan(got["plant.m"])
    with pytest.raises(ScenarioError, match="KEY=VALUE"):
        parse_overrides(["ftsmc.k_1y"])


# --------------------------------------------------------------------------- TOML

@pytest.mark.parametrize("overrides", [
    {},
    {"ftsmc.variant": "literal", "ntsmc.variant": "literal"},
    {"ftsmc.k_1y": 0.1 + 0.2, "initial.theta": -1.2345678901234567, "sim.substeps": 3,
     "disturbance.phi.phase": 1e-300, "description": 'quote " and \\ backslash'},
])
def test_toml_round_trip(tmp_path, overrides):
    sc = load_scenario("paper", overrides)
    text = scenario_to_toml(sc)
    parsed = tomllib.loads(text)
    assert parsed["name"] == "paper"
    assert "variant" not in parsed["ftsmc"]  # the resolved keys, not the shorthand
    path = write_toml(tmp_path / "rt.toml", text)
    back = load_scenario(str(path))
    assert back == sc
    assert scenario_to_toml(back) == text


def test_base_inherits_the_rest(tmp_path, paper):
    path = write_toml(tmp_path / "mine.toml", 'base = "paper"\n[ftsmc]\nk_1y = 3.0\n')
    sc = load_scenario(str(path))
    assert sc.ftsmc.k_1y == 3.0
    assert sc.replace(name=paper.name, description=paper.description,
                      ftsmc=paper.ftsmc) == paper
    assert dataclasses.replace(sc.ftsmc, k_1y=2.5) == paper.ftsmc


def test_base_chain_and_override_order(tmp_path, paper):
    first = write_toml(tmp_path / "first.toml", 'base = "paper-nominal"\n[plant]\nm = 2.0\n')
    second = write_toml(tmp_path / "second.toml",
                        f'base = "{first}"\n[plant]\ng = 9.0\n[disturbance.x]\namplitude = 0.5\n')
    sc = load_scenario(str(second), {"plant.g": 9.5})
    assert (sc.plant.m, sc.plant.g) == (2.0, 9.5)
    assert sc.disturbance.x.amplitude == 0.5
    assert sc.disturbance.y.amplitude == 0.0  # from paper-nominal
    assert sc.disturbance.x.omega == 40.0     # from paper
    assert sc.ftsmc == paper.ftsmc


def test_file_without_base_uses_defaults_and_file_name(tmp_path, paper):
    path = write_toml(tmp_path / "lean.toml", '[plant]\nm = 1.5\n')
    sc = load_scenario(str(path))
    assert sc.name == "lean"
    assert sc.plant.m == 1.5
    assert sc.model.m == 1.5
    assert sc.replace(name="paper", description=paper.description,
                      plant=paper.plant, model=paper.model) == paper


@pytest.mark.parametrize("values", [
    {"plant.m": 0.9, "sim.seed": 123},
    {"wind.turbulence.w20": 8.1, "ftsmc.k_1y": 3.0, "initial.x": 2},
    {"yaw.law": "literal"},
    {"wind.turbulence.intensity": "moderate"},
    {"ftsmc.variant": "literal"},
    {"noise.position_std": [0.1, 0.1, 0.1]},
])
def test_with_values_equals_load_scenario(values):
    """The Monte Carlo fast path builds the same Scenario as the full validation."""
    from quadsmc.scenario import with_values
    base = load_scenario("paper-dryden")
    assert with_values(base, values) == load_scenario(base, values)


@pytest.mark.parametrize("values", [{"plant.m": -1}, {"ntsmc.p_y": 1.0},
                                    {"wind.gust.duration": 100.0}, {"plant.m": float("nan")}])
def test_with_values_rejects_what_load_scenario_rejects(values):
    from quadsmc.scenario import with_values
    base = load_scenario("paper")
    with pytest.raises(ScenarioError) as fast:
        with_values(base, values)
    with pytest.raises(ScenarioError) as full:
        load_scenario(base, values)
    assert str(fast.value) == str(full.value)


# --------------------------------------------------------------------------- issue 7: the API

from quadsmc.params import Noise, Plant, Sim  # noqa: E402


@pytest.mark.parametrize("build,words", [
    (lambda p: p.replace(sim=Sim(duration=-1.0)), ["sim.duration", "-1.0", "> 0"]),
    (lambda p: p.replace(sim=Sim(substeps=0)), ["sim.substeps", "0"]),
    (lambda p: p.replace(sim=Sim(duration=1.0005)), ["sim.duration", "control periods"]),
    (lambda p: p.replace(plant=Plant(m=float("nan"))), ["plant.m", "nan"]),
    (lambda p: p.replace(plant="heavy"), ["plant", "must be a table"]),
    (lambda p: p.replace(noise=Noise(position_std=(0.1, 0.1))), ["noise.position_std"]),
    (lambda p: p.replace(name=3), ["name", "string"]),
    (lambda p: Scenario(sim=Sim(control_rate_hz=0.0)), ["sim.control_rate_hz"]),
    (lambda p: dataclasses.replace(p, ntsmc=dataclasses.replace(p.ntsmc, p_x=1.0)),
     ["ntsmc.p_x", "p/q"]),
], ids=["duration", "substeps", "periods", "nan", "not-a-table", "vector", "name", "rate",
        "cross-field"])
def test_simulate_validates_a_scenario_built_without_load_scenario(paper, build, words):
    """Whatever path built the Scenario, simulate() validates it: one ScenarioError naming the
    key, never the core's "this is a bug" RuntimeError."""
    with pytest.raises(ScenarioError) as info:
        quadsmc.simulate(build(paper), "ftsmc")
    message = str(info.value)
    assert "\n" not in message and "bug" not in message
    for word in words:
        assert word in message, (word, message)


def test_simulate_accepts_a_valid_scenario_built_by_hand(paper):
    built = Scenario(name="paper", description=paper.description)  # model.m = 0: the plant's
    result = quadsmc.simulate(built.replace(sim=Sim(duration=0.5)), "ftsmc")
    assert result.scenario.model.m == built.plant.m
    assert result.ok and len(result.t) == 501


@pytest.mark.parametrize("kwargs,words", [
    ({"controller": "lqr"}, ["controller", "'lqr'", "'ftsmc'"]),
    ({"controller": None}, ["controller"]),
    ({"record_every": -1}, ["record_every", "-1", ">= 0"]),
    ({"record_every": 1.5}, ["record_every", "1.5"]),
    ({"record_every": True}, ["record_every", "True"]),
    ({"record_every": "2"}, ["record_every", "'2'"]),
])
def test_simulate_refuses_bad_arguments(kwargs, words):
    with pytest.raises(ScenarioError) as info:
        quadsmc.simulate("paper", **{"controller": "ftsmc", **kwargs})
    for word in words:
        assert word in str(info.value)


def test_simulate_refuses_records_that_would_not_fit(monkeypatch):
    """simulate() knows its memory need (qs_record_count x QS_NRECORD x 8 bytes) before it
    allocates: with 1 MiB available, every step of 30 s (7.7 MB) is refused with the remedy;
    every 100th step (77 kB) and metrics only fly."""
    import quadsmc.limits
    monkeypatch.setattr(quadsmc.limits, "available_memory", lambda: 1 << 20)
    with pytest.raises(ScenarioError) as info:
        quadsmc.simulate("paper", "ftsmc")
    message = str(info.value)
    assert "30001 records" in message and "memory" in message and "record_every" in message
    assert len(quadsmc.simulate("paper", "ftsmc", record_every=100).t) == 301
    assert quadsmc.simulate("paper", "ftsmc", record_every=0).records.shape[0] == 0


def test_numpy_scalars_are_numbers():
    np = pytest.importorskip("numpy")
    sc = load_scenario("paper-dryden", {"sim.substeps": np.int64(2), "plant.m": np.float32(1.5),
                                        "ftsmc.k_1y": np.int32(3), "sim.seed": np.uint64(7),
                                        "wind.turbulence.enabled": np.bool_(True),
                                        "noise.position_std": np.array([0.0, 0.1, 0.2])})
    assert sc.sim.substeps == 2 and type(sc.sim.substeps) is int
    assert sc.plant.m == 1.5 and type(sc.plant.m) is float
    assert sc.ftsmc.k_1y == 3.0 and type(sc.ftsmc.k_1y) is float
    assert sc.sim.seed == 7 and type(sc.sim.seed) is int
    assert sc.wind.turbulence.enabled is True
    assert sc.noise.position_std == (0.0, 0.1, 0.2)
    assert all(type(v) is float for v in sc.noise.position_std)
    assert scenario_to_toml(sc)  # plain Python values: TOML can write them
    # through replace() and simulate() too
    paper = load_scenario("paper")
    result = quadsmc.simulate(paper.replace(sim=Sim(duration=np.float64(0.5),
                                                    substeps=np.int64(2))),
                              "ntsmc", record_every=np.int64(10))
    assert len(result.t) == 101


@pytest.mark.parametrize("value,key", [("np.bool_(True)", "plant.m"), ("np.float64('nan')",
                                                                        "plant.m"),
                                       ("np.float32(2.5)", "sim.substeps"),
                                       ("np.int64(1)", "wind.turbulence.enabled"),
                                       ("np.complex128(1)", "plant.m")])
def test_numpy_values_of_the_wrong_kind_are_refused(value, key):
    np = pytest.importorskip("numpy")
    with pytest.raises(ScenarioError) as info:
        load_scenario("paper", {key: eval(value, {"np": np})})
    assert key in str(info.value)


@pytest.mark.parametrize("text,expected", [("sim.substeps=2.0", 2), ("plant.m=1_500e-3", 1.5),
                                           ("sim.seed=0x10", 16), ("plant.m=2", 2.0)])
def test_set_and_toml_numbers(tmp_path, text, expected):
    """--set values and TOML values are TOML numbers: any TOML spelling of a number works where
    a number is expected, an integral float where an integer is."""
    key, _, value = text.partition("=")
    from_set = load_scenario("paper", parse_overrides([text]))
    table, name = key.rsplit(".", 1)
    path = write_toml(tmp_path / "n.toml", f'base = "paper"\n[{table}]\n{name} = {value}\n')
    from_file = load_scenario(str(path))
    for sc in (from_set, from_file):
        got = getattr(getattr(sc, table), name)
        assert got == expected and type(got) is type(expected)


def test_toml_integer_beyond_a_double_is_refused():
    with pytest.raises(ScenarioError, match="plant.m"):
        load_scenario("paper", parse_overrides(["plant.m=" + "9" * 400]))


def test_scenario_text_without_values_is_refused():
    with pytest.raises(ScenarioError, match="scenario text: sets no value"):
        load_scenario("# a comment\n\n")


@pytest.mark.parametrize("sets", [{"sim.duration": 1.05, "sim.control_rate_hz": 10},
                                  {"wind.turbulence.enabled": True,
                                   "wind.turbulence.update_hz": 300.0}])
def test_with_values_refuses_rounding_like_load_scenario(sets):
    """The Monte Carlo fast path refuses what the loop would round, as load_scenario does."""
    from quadsmc.scenario import with_values
    base = load_scenario("paper")
    with pytest.raises(ScenarioError) as fast:
        with_values(base, sets)
    with pytest.raises(ScenarioError) as full:
        load_scenario(base, sets)
    assert str(fast.value) == str(full.value)
