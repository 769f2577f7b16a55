"""Write the stored results of the simultaneous model that
tests/solvers/test_simultaneous_regression.py compares every later version of its compiled lane
with (counts, outcomes and messages identical, every float bit for bit with the libraries that
wrote it, recorded in the file):

    python tools/make_simultaneous_reference.py   # writes tests/solvers/data/simultaneous_reference.npz

Run it only to record a deliberate change of the model's results (and say why in the changelog):
the file is the memory of what the lane gave before it was made faster. The runs are those of
tests/simultaneous_reference.py.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "tests" / "solvers" / "data" / "simultaneous_reference.npz"


def main() -> int:
    sys.path.insert(0, str(ROOT / "tests"))
    from simultaneous_reference import ENVIRONMENT_KEY, arrays, runs
    from stored_environment import environment

    stored = {f"{tag}:{name}": value for tag, res in runs() for name, value in arrays(res).items()}
    stored[ENVIRONMENT_KEY] = np.array(json.dumps(environment()))  # to the bit only with these
    np.savez_compressed(OUT, **stored)
    print(f"{OUT}: {len(stored)} arrays")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
