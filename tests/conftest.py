import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from hypothesis import HealthCheck, settings  # noqa: E402

# the workflow's script helpers (workflow/scripts/_helpers.py), importable as the scripts import them
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "workflow" / "scripts"))

# CI: fixed seed (derandomised) and at least 200 examples per property test.
settings.register_profile(
    "ci", derandomize=True, max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("dev", max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
# More fuzzing on demand: HYPOTHESIS_PROFILE=fuzz (randomised, 20,000 config examples).
settings.register_profile("fuzz", max_examples=20_000, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))
