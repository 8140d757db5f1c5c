"""The physical and run parameters: one table of names shared by scene files, keyword
overrides (`Simulation.from_scene(..., sigma=0.1)`), the command line (`--set sigma=0.1`) and
the window's tuning keys.

The core parameters below belong to no single method; each pressure solver and force declares
its own (`PARAMS` on its class). `ParameterTable` merges them with the method choices; it is
built where the methods are known (`taichi_sph/registry.py`), so this layer imports none.
"""

import difflib
import math

from .errors import ConfigError
from .param import Param

CORE = {
    "particles": Param(
        int,
        2000,
        1,
        2_000_000,
        "",
        "fluid particles at the start; sets the particle spacing",
        layout=True,
    ),
    "capacity": Param(
        int,
        0,
        0,
        4_000_000,
        "",
        "most fluid particles the run can hold (spills, drops); 0 = automatic",
        layout=True,
    ),
    "spare_boxes": Param(
        int,
        0,
        0,
        8,
        "",
        "boxes kept in reserve that drop_box (the window's b key) drops into the run",
        layout=True,
    ),
    "packing": Param(
        str,
        "hexagonal",
        None,
        None,
        "",
        "start lattice of the water (jittered: a square one, each particle moved up to 15 % of "
        "a spacing, seeded)",
        ("hexagonal", "square", "jittered"),
        layout=True,
    ),
    "support_factor": Param(
        float, 2.0, 1.5, 4.0, "", "kernel support radius in particle spacings", layout=True
    ),
    "rest_density": Param(
        float, 1000.0, 0.0, 1e5, "kg/m^3", "rest density rho0", low_open=True, layout=True
    ),
    "sigma": Param(
        float,
        0.0728,
        0.0,
        1e3,
        "N/m",
        "surface tension coefficient (water: 0.0728)",
        tune=("times", 1.25),
    ),
    "gravity": Param(
        float,
        9.81,
        -1e4,
        1e4,
        "m/s^2",
        "gravitational acceleration, pointing down the y axis",
        tune=("plus", 1.0),
    ),
    "gravity_ramp": Param(
        float,
        0.0,
        0.0,
        1e3,
        "s",
        "gravity rises smoothly from 0 to its value over this time from the start, so that water "
        "laid out at rest settles without ringing (Adami et al. 2012); 0 = all at once",
    ),
    "time_step": Param(float, 0.0, 0.0, 1.0, "s", "fixed time step; 0 = adaptive"),
    "time_step_factor": Param(
        float,
        1.0,
        0.0,
        100.0,
        "",
        "scales every time-step limit (1 = the textbook limits)",
        low_open=True,
        tune=("times", 1.25),
    ),
    "duration": Param(
        float, 3.0, 0.0, 1e5, "s", "simulated seconds a headless run covers", low_open=True
    ),
    "fps": Param(int, 30, 1, 240, "1/s", "frames per simulated second in outputs"),
}

# Speed-accuracy presets: each pressure solver scales its own parameters for "fast" and
# "accurate" (`QUALITY` on its class); "balanced" is the scene as written.
QUALITIES = ("fast", "balanced", "accurate")

# Parameters renamed since a scene file may have used them: old name -> new name.
RENAMED = {"density_error": "density_tolerance", "divergence_error": "divergence_tolerance"}


def suggest(name, candidates):
    """' (did you mean X?)' for the nearest candidate, or ''."""
    close = difflib.get_close_matches(name, list(candidates), n=1, cutoff=0.5)
    return f" (did you mean '{close[0]}'?)" if close else ""


class ParameterTable:
    """Every parameter by name: the method choices (one per registry, its names as choices),
    the core parameters, then each registered method's own, merged (a name declared twice
    must be declared alike). Derived again whenever a registry changes."""

    def __init__(self, core, choosers, always_on):
        self.core, self.choosers, self.always_on = dict(core), tuple(choosers), tuple(always_on)
        self._specs, self._versions = None, None

    def specs(self):
        versions = tuple(methods.version for methods in self.choosers)
        if versions != self._versions:
            self._specs, self._versions = self._merge(), versions
        return self._specs

    def _merge(self):
        out = {}
        for methods in self.choosers:
            out[methods.parameter] = Param(
                str, methods.default, None, None, "", methods.help, methods.names()
            )
        out.update(self.core)
        declared = [methods.params() for methods in self.choosers]
        declared += [method.PARAMS for method in self.always_on]
        for params in declared:
            for name, spec in params.items():
                if out.setdefault(name, spec) != spec:
                    raise ValueError(f"parameter {name} is declared twice, differently")
        return out

    def __getitem__(self, name):
        return self.specs()[name]

    def __contains__(self, name):
        return name in self.specs()

    def __iter__(self):
        return iter(self.specs())

    def items(self):
        return self.specs().items()

    def defaults(self):
        """Each parameter's default value."""
        return {name: spec.default for name, spec in self.items()}

    def layout_names(self):
        """The parameters that fix the particle layout: they take effect only in a new
        Simulation."""
        return tuple(name for name, spec in self.items() if spec.layout)

    def chooser(self, parameter):
        """The registry chosen by `parameter` (pressure_solver, surface_tension)."""
        return next(methods for methods in self.choosers if methods.parameter == parameter)

    def coerce(self, name, value, where="parameter"):
        """Check one parameter's name, type and range; return the value as its proper type.

        Strings (from --set or a scene file) are converted; other types must match."""
        params = self.specs()
        if name not in params:
            if name in RENAMED:
                raise ConfigError(f"{where} '{name}' is now called '{RENAMED[name]}'")
            known = ", ".join(params)
            raise ConfigError(f"unknown {where} '{name}'{suggest(name, params)}; known: {known}")
        spec = params[name]
        value = _convert(name, value, spec)
        if spec.choices and value not in spec.choices:
            raise ConfigError(
                f"{name} = '{value}' is not one of {', '.join(spec.choices)}"
                f"{suggest(str(value), spec.choices)}"
            )
        if spec.low is not None:
            too_low = value <= spec.low if spec.low_open else value < spec.low
            if too_low or value > spec.high:
                bound = f"above {spec.low}" if spec.low_open else f"at least {spec.low}"
                raise ConfigError(
                    f"{name} = {value} is out of range: it must be {bound} and at most "
                    f"{spec.high} {spec.unit}".rstrip()
                )
        return value

    def checked(self, params, where="parameter"):
        """A dict of parameters, each checked by `coerce`."""
        return {name: self.coerce(name, value, where) for name, value in params.items()}

    def parse_assignment(self, text):
        """'KEY=VALUE' from --set -> (name, value), checked."""
        key, sep, raw = text.partition("=")
        if not sep or not key.strip() or not raw.strip():
            raise ConfigError(
                f"--set '{text}' is malformed: expected KEY=VALUE, for example --set sigma=0.05"
            )
        name = key.strip()
        return name, self.coerce(name, raw.strip(), where="--set name")

    def quality(self, name, params):
        """The overrides of the speed-accuracy preset `name` for `params` (the values in force):
        the chosen pressure solver's factors on its own parameters."""
        if name not in QUALITIES:
            raise ConfigError(
                f"unknown quality '{name}'{suggest(str(name), QUALITIES)}; "
                f"known: {', '.join(QUALITIES)}"
            )
        solvers = self.chooser("pressure_solver")
        solver = solvers[self.coerce("pressure_solver", params["pressure_solver"])].method
        preset = solver.QUALITY.get(name, {})
        return {key: params[key] * factor for key, factor in preset.items()}


def _convert(name, value, spec):
    if isinstance(value, str) and spec.kind is not str:
        try:
            if spec.kind is int and float(value).is_integer():
                value = spec.kind(float(value))
            else:
                value = spec.kind(value)
        except (ValueError, OverflowError):
            article = "an integer" if spec.kind is int else "a number"
            raise ConfigError(f"{name} = '{value}' is not {article}") from None
    if spec.kind is float and isinstance(value, (int, float)) and not isinstance(value, bool):
        value = float(value)
        if not math.isfinite(value):
            raise ConfigError(f"{name} = {value} is not a finite number")
        return value
    if spec.kind is int and isinstance(value, float) and value.is_integer():
        return int(value)
    if not isinstance(value, spec.kind) or isinstance(value, bool):
        raise ConfigError(f"{name} = {value!r} has the wrong type: expected {spec.kind.__name__}")
    return value
