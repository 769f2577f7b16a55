# Calibration study: for every Table 2 case, the region of the (p_gt, x_0,2-3) plane in which
# the model's outcome sequence inside the experimental velocity range equals the observed one
# (cradle.analysis.calibration). Driven by the top-level `calibration:` section of
# config/config.yaml (every key optional), validated at parse time with the rest of the config
# (cradle.config.calibration.settings_from_config). Part of the default target; also
#
#   snakemake -c2 calibration
#
# Outputs: results/calibration.nc (CF dataset), results/calibration.md (per-case p_gt interval
# and the answer to "one p_gt for all cases?"), results/figures/calibration.png.

if CFG.calibration is not None:

    rule calibration_study:
        input:
            kernels=kernels("closed_form"),
            stale=library_stale_inputs(f"{RESULTS}/calibration.nc"),
        output:
            nc=f"{RESULTS}/calibration.nc",
            md=f"{RESULTS}/calibration.md",
            png=report(
                f"{RESULTS}/figures/calibration.png",
                caption="../report/calibration.rst",
                category="Calibration",
                labels={"name": "calibration region (figure)"},
            ),
        log:
            f"{RESULTS}/logs/calibration.log",
        benchmark:
            f"{RESULTS}/benchmarks/calibration.tsv"
        threads: 1
        resources:
            mem_mb=1000,
            runtime=10,
        params:
            library=lambda w: LIBRARY_DIGEST,
            entry=lambda w: canonical_json(config["calibration"] or {}),
            max_lanes=MAX_LANES,
        script:
            "../scripts/calibration.py"

    rule calibration:
        input:
            rules.calibration_study.output,

    DEFAULT_TARGETS += [
        f"{RESULTS}/calibration.nc",
        f"{RESULTS}/calibration.md",
        f"{RESULTS}/figures/calibration.png",
    ]
