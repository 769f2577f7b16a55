"""cradle: normal two- and three-body collisions between wetted particles.

Implements Donahue, Hrenya, Davis, Nakagawa, Zelinskaya & Joseph (2010),
"Stokes' cradle: normal three-body collisions between wetted particles",
J. Fluid Mech., with its comparison models, as a workflow-managed study.
SI units inside.

The package is layered; each layer imports only the layers below it:

``physics``   parameters, lubrication (eqs 4-8), rebound criteria (eqs 11-13), models as data
``solvers``   one result type per problem, a solver registry, one module per method
``analysis``  transitions and critical Stokes numbers, boundaries, regime maps, uncertainty,
              work-precision, calibration
``io``        the data library, CF-labelled datasets, atomic writes
``config``    validation of a whole workflow config into typed studies
``report``, ``plot``   claims and tables, figures
``cli``, ``bench``     the ``cradle`` command
"""

from __future__ import annotations

from cradle._version import __version__
from cradle.errors import CradleInputError
from cradle.io.library import Library, load_library
from cradle.physics.constants import P_ATM, P_GT_DEFAULT
from cradle.physics.models import MODELS, build_pairs, criteria_for, get_model
from cradle.physics.parameters import ThreeBodyCase, TwoBodyCase
from cradle.physics.validity import ValidityThresholds
from cradle.solvers.base import TwoBodyResult
from cradle.solvers.collide import collide, two_body
from cradle.solvers.ode.solver import ODEOptions
from cradle.solvers.registry import solve_pair
from cradle.solvers.series import ThreeBodyResult, series, three_body

__all__ = [
    "__version__",
    "collide",
    "two_body",
    "three_body",
    "series",
    "solve_pair",
    "ODEOptions",
    "MODELS",
    "get_model",
    "build_pairs",
    "criteria_for",
    "load_library",
    "Library",
    "ThreeBodyCase",
    "TwoBodyCase",
    "ThreeBodyResult",
    "TwoBodyResult",
    "CradleInputError",
    "P_ATM",
    "P_GT_DEFAULT",
    "ValidityThresholds",
]
