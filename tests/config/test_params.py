"""The one parameter table: the core parameters and each method's own, checked alike."""

import pytest

from taichi_sph import ConfigError, registry
from taichi_sph.config.method_registry import MethodRegistry
from taichi_sph.config.param import Param
from taichi_sph.config.params import CORE, ParameterTable

PARAMETERS = registry.PARAMETERS


def test_a_method_parameter_is_checked_like_a_core_one():
    assert PARAMETERS.parse_assignment("normal_threshold=0.5") == ("normal_threshold", 0.5)
    with pytest.raises(
        ConfigError, match="sound_speed = 0.0 is out of range: it must be above 0.0"
    ):
        PARAMETERS.coerce("sound_speed", "0")  # WCSPH's
    with pytest.raises(
        ConfigError,
        match="surface_tension = 'bekcer' is not one of .* \\(did you mean 'becker'\\?\\)",
    ):
        PARAMETERS.coerce("surface_tension", "bekcer")


def test_a_renamed_parameter_names_its_new_name():
    with pytest.raises(ConfigError, match="'density_error' is now called 'density_tolerance'"):
        PARAMETERS.parse_assignment("density_error=0.1")


def test_layout_parameters_are_marked_and_refused_live(ti_cpu):
    from taichi_sph import Simulation

    assert set(PARAMETERS.layout_names()) == {
        "particles", "capacity", "spare_boxes", "packing", "support_factor", "rest_density",
        "cohesion_range",  # Becker's: it sizes the cohesion's own lists
        "akinci_range",  # Akinci's: it sizes its grid scan
    }  # fmt: skip
    sim = Simulation.from_scene("drop", particles=100)
    with pytest.raises(ConfigError, match="support_factor changes the particle layout"):
        sim.set_param("support_factor", 3.0)
    sim.set_param("sigma", 0.1)  # a live one
    assert sim.coefficients()["SurfaceTension_Becker2007.sigma"] == pytest.approx(0.1)


class A:
    PARAMS = {"k": Param(float, 1.0, 0.0, 2.0, "", "a")}


class B:
    PARAMS = {"k": Param(float, 2.0, 0.0, 2.0, "", "b")}


def test_two_methods_may_not_declare_one_name_differently():
    methods = MethodRegistry("thing", "a thing", default="a")
    methods.add("a", A, "first")
    methods.add("b", B, "second")
    with pytest.raises(ValueError, match="parameter k is declared differently"):
        methods.params()
    assert "k" not in PARAMETERS


def test_the_table_follows_its_registries():
    methods = MethodRegistry("thing", "a thing", default="a")
    methods.add("a", A, "first")
    table = ParameterTable(CORE, (methods,), ())
    assert table["thing"].choices == ("a",) and table["k"].default == 1.0
    methods.add("c", None, "none")
    assert table["thing"].choices == ("a", "c")  # derived again after the change
    methods.remove("a")
    assert "k" not in table and table["thing"].choices == ("c",)


def test_presets_scale_the_chosen_solvers_own_parameters():
    params = {**PARAMETERS.defaults(), "pressure_solver": "wcsph", "sound_speed": 30.0}
    assert PARAMETERS.quality("accurate", params) == {"sound_speed": 60.0}
    assert PARAMETERS.quality("balanced", params) == {}
    with pytest.raises(ConfigError, match="unknown quality 'quick'"):
        PARAMETERS.quality("quick", params)


def test_every_tunable_parameter_says_how_a_key_press_changes_it():
    tunable = {name: spec.tune for name, spec in PARAMETERS.items() if spec.tune is not None}
    assert {"sigma", "gravity", "viscosity", "sound_speed", "density_tolerance"} <= set(tunable)
    for how, amount in tunable.values():
        assert how in ("times", "plus") and amount > 0 and (how == "plus" or amount > 1)
