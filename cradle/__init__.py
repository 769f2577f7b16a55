"""cradle: normal two- and three-body collisions between wetted particles.

Implements Donahue, Hrenya, Davis, Nakagawa, Zelinskaya & Joseph (2010),
"Stokes' cradle: normal three-body collisions between wetted particles",
J. Fluid Mech., with its comparison models, as a workflow-managed study.
SI units inside.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("cradle")
except PackageNotFoundError:  # running from a source tree without installing
    __version__ = "0.1.0+unknown"

from .collide import collide, two_body  # noqa: E402
from .constants import P_ATM, P_GT_DEFAULT  # noqa: E402
from .errors import CradleInputError  # noqa: E402
from .models import MODELS, build_pairs, criteria_for, get_model  # noqa: E402
from .params import Library, ThreeBodyCase, TwoBodyCase, load_library  # noqa: E402
from .threebody import ThreeBodyResult, series, three_body  # noqa: E402
from .twobody import ODEOptions, TwoBodyResult, solve_pair  # noqa: E402

__all__ = [
    "__version__", "collide", "two_body", "three_body", "series", "solve_pair", "ODEOptions",
    "MODELS", "get_model", "build_pairs", "criteria_for", "load_library", "Library",
    "ThreeBodyCase", "TwoBodyCase", "ThreeBodyResult", "TwoBodyResult", "CradleInputError",
    "P_ATM", "P_GT_DEFAULT",
]
