"""The registry is the one list of method names: the parameter choices, --help, the window's
cycle key and its help overlay, and the method table of docs/methods.md all follow it."""

import re
import subprocess
import sys

import pytest
from conftest import ROOT

from taichi_sph import registry
from taichi_sph.app.controls import MODELS, help_rows


@pytest.mark.parametrize("methods", registry.CHOOSERS, ids=lambda m: m.parameter)
def test_parameter_choices_are_the_registered_names(methods):
    spec = registry.PARAMETERS[methods.parameter]
    assert spec.choices == methods.names() and spec.default == methods.default in methods.names()


def test_every_method_declares_its_parameters_into_the_one_table():
    params = registry.PARAMETERS
    for methods in registry.CHOOSERS:
        for entry in methods.entries.values():
            for name, spec in getattr(entry.method, "PARAMS", {}).items():
                assert params[name] is spec, (entry.name, name)
    for method in registry.ALWAYS_ON:
        assert set(method.PARAMS) <= set(params)
    assert "normal_threshold" in params and "sound_speed" in params  # Brackbill's, WCSPH's


def test_the_window_cycles_the_live_models_and_its_help_says_so():
    live = ("becker", "brackbill", "akinci", "none")
    assert MODELS == registry.SURFACE_TENSION.live_names() == live
    (text,) = [text for keys, text in help_rows() if keys == ["m"]]
    assert text == "surface tension: " + " / ".join(MODELS)


def test_help_lists_every_method_and_parameter():
    out = subprocess.run(
        [sys.executable, str(ROOT / "main.py"), "--help"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0
    for methods in registry.CHOOSERS:
        for entry in methods.entries.values():
            assert re.search(rf"^  {entry.name} +{re.escape(entry.help)}$", out.stdout, re.M), (
                entry.name
            )
    for name in registry.PARAMETERS:
        assert re.search(rf"^  {name} ", out.stdout, re.M), name


def test_the_docs_method_table_matches_the_registry():
    page = (ROOT / "docs" / "methods.md").read_text()
    rows = re.findall(r"^\| `(\w+)` \| `(\w+)` \| (.+?) \|$", page, re.M)
    expected = [
        (m.parameter, e.name, e.help) for m in registry.CHOOSERS for e in m.entries.values()
    ]
    assert rows == expected


def test_the_docs_parameter_table_lists_every_parameter():
    """Every name of the one parameter table (core and each method's) has its row in
    docs/parameters.md, and no row names a parameter that is not there."""
    page = (ROOT / "docs" / "parameters.md").read_text()
    table = page[page.index("| name | default | unit | meaning |") :].split("\n\n")[0]
    rows = re.findall(r"^\| (\w+) \|", table, re.M)[1:]  # after the header
    assert sorted(rows) == sorted(registry.PARAMETERS)
