"""Benchmark of cradle.analysis.uncertainty (issue 9): wall time of the default study (all eight Table 2
cases, the config's `uncertainty.table2` entry) and the agreement of its outcome sets with a dense
reference (4x the samples per input, more refinement and check points) on two cases.

    python benchmarks/uncertainty_bench.py [--quick]

Prints seconds per case, the total, and for the reference cases the fraction of the St axis (log
measure) on which the default band's outcome set differs from the reference's.
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np
import yaml

import cradle.analysis.uncertainty as U
import cradle.config.uncertainty as config_uncertainty
import cradle.io.uncertainty as io_uncertainty
import cradle.report.uncertainty as report_uncertainty
from cradle import load_library


def _masks(ds, case, probe):
    bands = U.case_bands(ds, case)
    edges = np.array([b[0] for b in bands] + [bands[-1][1]])
    masks = np.array([b[2] for b in bands])
    return masks[np.clip(np.searchsorted(edges, probe, side="right") - 1, 0, masks.size - 1)]


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="skip the dense reference")
    args = ap.parse_args()
    with open("config/config.yaml", encoding="utf-8") as fh:
        entry = yaml.safe_load(fh)["uncertainty"]["table2"]
    lib = load_library()
    study = config_uncertainty.study_from_config("table2", entry, lib)
    t0 = time.perf_counter()
    ds = io_uncertainty.uncertainty_dataset(study)
    total = time.perf_counter() - t0
    for c in ds.case.values:
        print(
            f"{str(c):10s} {float(ds.compute_time.sel(case=c)):6.2f} s  {int(ds.model_calls.sel(case=c)):4d} calls "
            f"{int(ds.n_points.sel(case=c)):4d} points  check_added={float(ds.check_added_fraction.sel(case=c)):.2e}"
        )
    print(f"default study, {ds.sizes['case']} cases: {total:.1f} s wall (limit 120 s)")
    if args.quick:
        return 0
    ref_cases = ["hmu_cs_tk", "lmu_ss_tn"]
    dense = dict(entry, cases=ref_cases, refine_levels=4, n_check=64, n_stokes=320)
    dense["inputs"] = {k: dict(v, samples=4 * (v.get("samples", 9) - 1) + 1) for k, v in entry["inputs"].items()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        ref = io_uncertainty.uncertainty_dataset(config_uncertainty.study_from_config("dense", dense, lib))
    print(f"dense reference ({', '.join(ref_cases)}): {time.perf_counter() - t0:.1f} s")
    lo, hi = study.st_range
    probe = np.geomspace(lo, hi, 50000)
    for c in ref_cases:
        diff = np.mean(_masks(ds, c, probe) != _masks(ref, c, probe))
        print(f"{c}: outcome set differs from the dense reference on {diff:.2e} of the St axis")
        print(f"   default: {report_uncertainty.robustness_summary(ds, c, 5)}")
        print(f"   dense:   {report_uncertainty.robustness_summary(ref, c, 5)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
