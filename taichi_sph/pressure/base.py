"""What a pressure solver supplies to the stepper (core/stepper.py), which owns the rest:
batches, the clock, neighbour-list upkeep, the statistics and the wall guard.

Per step the stepper calls, in order:
- `lists_rebuilt(nb)` after it rebuilt the neighbour lists (nb wall particles, else 0);
- `densities(n, dt)`: rho of fluid particles 0..n-1, by the solver's own density sum and
  kernel, and whatever the solver derives from it;
- the active forces' passes (`ForceSet.prepare`);
- the stages of `stages(forces)`, from there to the end of the step: `Block`s of passes and
  `Iteration`s (core/stepper.py), every particle ending in `Context.move`. The non-pressure
  terms are the ForceSet's, the same whatever the solver.

A solver also declares its parameters (`PARAMS`, each live-tunable one with its `tune`), its
speed-accuracy presets (`QUALITY`), the settings the bench sweeps (`BENCH_SETTINGS`), those
under which its pressure is converged (`CONVERGED`), its calibration (`calibrate`), its
time-step limit (`limit_name`, `time_step_limit`), its own divergence rule (`diverged` on the
device, `check` in Python, with the parameter to change in each message), what it knows of
which walls are dry (`wall_wet`) and the scales of speed and pressure a picture of it is
coloured by (`scales`).
"""

import taichi as ti


@ti.data_oriented
class PressureSolver:
    PARAMS = {}
    # quality name ("fast", "accurate") -> {parameter: factor on the value in force}
    QUALITY = {}
    # settings the bench compares with the scene as written: {parameter: factor} each
    BENCH_SETTINGS = ()
    # parameter values ({name: value} each) the bench's tanks at rest also run with
    REST_OPTIONS = ()
    # parameter values ({name: value}) under which its pressure is the converged one rather
    # than its tolerance's, for measurements of the pressure itself (validate's Laplace drops)
    CONVERGED = {}
    limit_name = None
    more_limits = ()  # its own further time-step limits (objects with limit_name, time_step_limit)
    # Neighbour lists reach this fraction of the support further, so they last several steps
    LIST_SKIN = 0.25
    # quantity -> what to change, for SimulationDiverged's messages
    REMEDIES = {
        "velocity": "lower time_step_factor",
        "density": "lower time_step_factor",
        "neighbours": "lower time_step_factor (or support_factor)",
    }

    def __init__(self, context):
        self.context = context

    def calibrate(self, params):
        """Set the solver's coefficients from the parameters in force."""

    def activate(self):
        """The solver takes over particles it has not followed (a reset, a switch of solver)."""

    def start(self, x, params):
        """The scene starts from positions x (N, 2) at rest, in the order they were added."""

    def status(self):
        """What the last step's solve did, for the HUD and the summary: iterations (of the
        last step and on average since the solver took over) and the density error it
        reached, as a fraction; an explicit solver reports none of these."""
        return {}

    def stages(self, forces):
        """The step's stages after the densities: a tuple of core.stepper.Block / Iteration."""
        raise NotImplementedError

    @ti.func
    def lists_rebuilt(self, nb):
        pass

    @ti.func
    def wall_wet(self, b):
        """0 where wall particle b is known to have no fluid within a support this step, so
        its wall accelerations are all 0 (a body's load pass skips its scan); 1 where it may."""
        return 1

    @ti.func
    def diverged(self):
        """1 where this step's statistics show a blown-up run by this solver's own rule."""
        return 0

    def check(self, stats, params):
        """(quantity, what happened) where the statistics break this solver's rule, else None."""
        return None

    def scales(self, params):
        """(low, high) per colouring of the picture: speed (m/s), density (kg/m^3), pressure
        (Pa)."""
        rho0 = params["rest_density"]
        return {"density": (0.98 * rho0, 1.02 * rho0)}
