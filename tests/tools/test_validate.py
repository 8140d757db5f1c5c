"""The validation command's measurements: the fit recovers a known oscillation, Rayleigh's
and Laplace's laws hold for Brackbill where docs/surface-tension.md says, and bad input is
named."""

import math
import subprocess
import sys

import numpy as np
import pytest

from taichi_sph.core import reference
from taichi_sph.forces.surface_tension.becker2007 import virial_pressure
from taichi_sph.tools import validate

ROOT = validate.Path(__file__).resolve().parents[2]


def test_the_damped_fit_recovers_frequency_and_decay():
    t = np.linspace(0.0, 0.9, 100)
    y = 0.05 * np.exp(-1.5 * t) * np.cos(17.0 * t + 0.3) + 0.004
    w, g = validate.damped_fit(t, y, 15.0)
    assert w == pytest.approx(17.0, rel=0.005)
    assert g == pytest.approx(1.5, abs=0.05)


def test_rayleigh_frequency_is_the_2d_mode_2_law():
    # omega^2 = n (n^2 - 1) sigma / (rho R^3): 6 sigma / (rho R^3) for n = 2
    assert validate.rayleigh_omega(0.0728, 1000.0, 0.0113) == pytest.approx(
        math.sqrt(6 * 0.0728 / (1000 * 0.0113**3))
    )


def test_the_cohesion_virial_of_a_uniform_lattice_matches_its_integral():
    """p = -(rho0 k / 4) sum_j r^2 W on a lattice ~ -(rho0 k / 4) (2 pi / dx^2) int r^3 W dr."""
    dx, h = 1e-3, 5e-3
    g = np.arange(-12, 13) * dx
    x = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    centre = np.flatnonzero(np.all(np.abs(x) < 1e-12, axis=1))
    p = virial_pressure(x, centre, 2.0, reference.quartic, h, 1000.0)
    integral = reference.radial_moment(reference.quartic, h, 3)
    assert p == pytest.approx(-0.25 * 1000.0 * 2.0 * 2 * math.pi / dx**2 * integral, rel=0.02)


def test_brackbill_mode_2_period_is_rayleighs_at_the_papers_resolution(ti_cpu):
    """Measured +1.8 % at 625 (DFSPH); docs/surface-tension.md (python main.py validate)."""
    check = validate.rayleigh_check("brackbill", 625)
    assert check.note.startswith("decay")
    assert abs(check.error) < 0.1


def test_brackbill_laplace_pressure_of_a_round_drop(ti_cpu):
    """Measured -7.0 % for R = 8 mm at 625 and -8.9 % at 2,500 with WCSPH, whose interior
    pressure repeats within 0.3 % when the step changes by 10 % (DFSPH's at its own tolerance
    does not: the next test)."""
    check = validate.laplace_check("brackbill", 625, 0.008, solver="wcsph")
    assert check.expected == pytest.approx(0.0728 / check.radius)
    assert abs(check.error) < 0.1


def test_dfsph_laplace_pressure_is_the_converged_one_not_the_tolerances(ti_cpu):
    """DFSPH's drop with its CONVERGED settings: measured -4.4 % and -4.6 % (Brackbill, R = 8
    mm, 625) at the step and 0.9 of it, where at the solver's own 0.1 % tolerance the same
    drop read +0.6 % and +5.3 %, its 12 mm one +11 % and +48 % (docs/surface-tension.md)."""
    checks = [validate.laplace_check("brackbill", 625, 0.008, "dfsph", step=f) for f in (1.0, 0.9)]
    spread = validate.with_spread(checks[0], checks[1:]).spread
    assert spread < 0.01
    assert abs(checks[0].error) < 0.1
    assert validate.converged("dfsph")["density_tolerance"] <= 1e-3
    assert validate.converged("wcsph") == {}


@pytest.mark.parametrize(
    "args, message",
    [
        (["--model", "marangoni"], "invalid choice: 'marangoni'"),
        (["--solver", "iisph"], "invalid choice: 'iisph'"),
        (["--out-dir", "README.md"], "cannot write into 'README.md'"),
        (["--resolutions", "625,lots"], "'625,lots' is not a list of particle counts"),
        (["--resolutions", "4"], "of at least 16"),
    ],
)
def test_bad_validate_arguments_give_one_clear_message(args, message):
    result = subprocess.run(
        [sys.executable, "main.py", "validate", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert result.returncode == 2
    assert "Traceback" not in result.stderr
    assert message in result.stderr


def test_the_viscous_decay_is_the_2d_drops():
    """2 n (n - 1) nu / R^2: 4 nu / R^2 for mode 2 (3.13 1/s for the drop scene's nu = 1e-4 and
    R = 11.3 mm), 12 nu / R^2 for mode 3."""
    assert validate.viscous_decay(1e-4, 0.0113) == pytest.approx(4e-4 / 0.0113**2)
    assert validate.viscous_decay(1e-4, 0.0113, n=3) == pytest.approx(12e-4 / 0.0113**2)


def test_a_figure_that_moves_with_the_step_is_marked_noise():
    """The spread over the two steps is relative to the expected value; beyond the check's
    tolerance (10 % at 625, 5 % at 2,500) the note says so."""

    def period(measured, resolution=625):
        return validate.Check("rayleigh", "becker", 624, resolution, 0.0113, 0.36, measured, "s")

    steady = validate.with_spread(period(0.37), [period(0.38)])
    assert steady.spread == pytest.approx(0.01 / 0.36) and not steady.noise
    assert "NOISE" not in steady.note
    moved = validate.with_spread(period(0.37, 2500), [period(0.40, 2500)])
    assert moved.noise and "NOISE: moved 8.3% with the step (tolerance 5%)" in moved.note


def test_the_laplace_slope_is_free_of_a_bulk_offset():
    checks = [
        validate.Check("laplace", "becker", 300, 625, r, 0.0728 / r, 40.0 + 0.05 / r, "Pa")
        for r in validate.LAPLACE_RADII
    ]
    slope = validate.laplace_slope(checks)
    assert slope.measured == pytest.approx(0.05)
    assert slope.error == pytest.approx(0.05 / 0.0728 - 1.0)
    assert slope.note == "bulk offset 40 Pa"


def test_run_prints_and_writes_its_table(tmp_path, monkeypatch, capsys):
    """The command's output path, with the checks replaced by two known results."""
    done = [
        validate.Check(
            "roundness",
            "brackbill",
            625,
            625,
            0.0,
            1.0,
            0.97,
            "",
            "held",
            [(0.5, 0.9), (1.0, 0.97)],
        ),
        validate.Check(
            "rayleigh",
            "brackbill",
            624,
            625,
            0.0113,
            0.36,
            0.3665,
            "s",
            "decay 1.33 1/s",
            [(0.0, 0.06), (0.1, 0.0)],
        ),
    ]
    monkeypatch.setattr(validate, "checks", lambda *a: iter(done))
    validate.run(True, tmp_path / "out")
    printed = capsys.readouterr().out
    assert "mode-2 period vs Rayleigh: 0.3665 s against 0.36 (+1.8 %)" in printed
    rows = (tmp_path / "out" / "validate.csv").read_text().splitlines()
    assert rows[0].startswith("test,model,resolution") and len(rows) == 3
    assert (
        "| rayleigh | brackbill | 625 | 624 | 11.3 | 0.36 | 0.3665 | s | +1.8 |"
        in (tmp_path / "out" / "validate.md").read_text()
    )
    try:
        import matplotlib  # noqa: F401  (the optional [bench] extra)
    except ImportError:
        assert (
            "matplotlib is not installed" in printed
            and not (tmp_path / "out" / "validate.png").exists()
        )
    else:
        assert (tmp_path / "out" / "validate.png").stat().st_size > 10_000


@pytest.mark.parametrize("angle", [60.0, 90.0, 130.0])
def test_the_contact_angle_of_a_circular_cap(angle):
    """Particles a spacing apart filling a circular cap that meets the floor at `angle` (their
    centres half a spacing inside its arc and above the floor): the metric reads the angle."""
    from taichi_sph.tools.metrics import contact_angle

    dx, radius = 4e-4, 0.012
    centre_y = -radius * math.cos(math.radians(angle))
    across, up = np.arange(-40, 41) * dx, (np.arange(80) + 0.5) * dx  # 16 mm each side, 32 up
    x = np.stack(np.meshgrid(across, up), axis=-1).reshape(-1, 2)
    cap = x[np.hypot(x[:, 0], x[:, 1] - centre_y) < radius - 0.5 * dx] + [0.05, 0.0]
    assert contact_angle(cap, dx) == pytest.approx(angle, abs=3.0)
    assert math.isnan(contact_angle(cap + [0.0, 2 * dx], dx))  # off the floor


def test_akinci_adhesion_draws_a_film_back_to_the_asked_right_angle(ti_cpu):
    """Measured 90.6 degrees with DFSPH (89.8 at a 10 % shorter step), 90.0 with WCSPH: the
    receding angle is the asked one at 90 degrees (docs/surface-tension.md#contact-angles
    has the angles where it is not)."""
    check = validate.contact_angle_check("akinci", 625, 90.0, "film", solver="dfsph")
    assert check.note == "from the film (40 x 10 mm on the floor)"
    assert check.measured == pytest.approx(90.0, abs=validate.CONTACT_ANGLE_TOLERANCE)


def test_the_film_tension_check_is_run_for_the_pairwise_cohesions_only():
    """A CSF (Brackbill) has no pairs to sum, and no model has nothing to measure."""
    assert validate.carries_film_tension("becker") and validate.carries_film_tension("akinci")
    assert validate.carries_film_tension("becker_paper")
    assert not validate.carries_film_tension("brackbill")
    assert not validate.carries_film_tension("none")
    check = validate.Check("film tension", "becker", 900, 625, 0.0, 0.0728, 0.0306, "N/m")
    check.solver = "dfsph"
    assert "flat film" in validate.line(check) and "(-58.0 %)" in validate.line(check)
