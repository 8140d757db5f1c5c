"""The one list of method names, and the one parameter table they make. A method is one class
in one file; this file registers it in one line, and the parameter table, the command line's
choices and --help, the window's cycle keys, its help overlay, docs/methods.md's table,
validate, the bench, the soak and the contract tests all come from here (tests keep the docs
in step).

To add a surface-tension model: write forces/surface_tension/NAME_YEAR.py with a
`SurfaceTension` subclass (forces/base.py says what it supplies), then add one line below.
A pressure solver: pressure/NAME.py with a `PressureSolver` subclass (pressure/base.py),
and one line below. docs/architecture.md walks through both.
"""

from .config.method_registry import MethodRegistry
from .config.params import CORE, ParameterTable
from .forces.pointer import PointerForce
from .forces.surface_tension.akinci2013 import SurfaceTension_Akinci2013
from .forces.surface_tension.becker2007 import SurfaceTension_Becker2007
from .forces.surface_tension.brackbill1992 import SurfaceTension_Brackbill1992
from .forces.viscosity import Viscosity_Mueller2003
from .pressure.dfsph import TimeStepDFSPH
from .pressure.wcsph import TimeStepWCSPH

# fmt: off
PRESSURE_SOLVERS = MethodRegistry("pressure_solver", "pressure solver", default="dfsph")
PRESSURE_SOLVERS.add("dfsph", TimeStepDFSPH, "divergence-free SPH, Bender & Koschier 2015/2017: implicit, CFL step")  # noqa: E501
PRESSURE_SOLVERS.add("wcsph", TimeStepWCSPH, "weakly compressible SPH, Tait equation (the paper's method)")  # noqa: E501

SURFACE_TENSION = MethodRegistry("surface_tension", "surface-tension model", default="becker")
SURFACE_TENSION.add("becker", SurfaceTension_Becker2007, "Becker & Teschner 2007 cohesion (eq. 12), eq. 6's kernel")  # noqa: E501
SURFACE_TENSION.add("becker_paper", SurfaceTension_Becker2007, "eq. 12 with eqs. 13-15's kernel as printed", live=False, kernel="paper")  # noqa: E501
SURFACE_TENSION.add("brackbill", SurfaceTension_Brackbill1992, "Brackbill 1992 CSF, curvature minus the divergence of the unit normal")  # noqa: E501
SURFACE_TENSION.add("brackbill_paper", SurfaceTension_Brackbill1992, "eq. 11 as printed, curvature -lap(c)", live=False, curvature="paper")  # noqa: E501
SURFACE_TENSION.add("akinci", SurfaceTension_Akinci2013, "Akinci, Akinci & Teschner 2013 cohesion and curvature, 2D-normalised")  # noqa: E501
SURFACE_TENSION.add("none", None, "no surface tension: none of its passes is compiled")
# fmt: on

# Chosen by a parameter each; ALWAYS_ON forces act in every run (the pointer's only while a
# button is held in the window: Simulation.set_pointer).
CHOOSERS = (PRESSURE_SOLVERS, SURFACE_TENSION)
ALWAYS_ON = (Viscosity_Mueller2003, PointerForce)

PARAMETERS = ParameterTable(CORE, CHOOSERS, ALWAYS_ON)
