"""Snakemake script (rule grid_error): the discretisation error of a study's grid models for one case -> JSON."""

import json

from _helpers import mock_snakemake, run

from cradle.io.datasets import write_text
from cradle.io.provenance import digest
from cradle.runner.grid_error import run_grid_error


def main(snakemake, log):
    spec = json.loads(snakemake.params.spec)
    # the spec it was computed from, by which the workflow tells a stale estimate from a current one
    est = {"spec_digest": digest(spec), **run_grid_error(spec)}
    write_text(json.dumps(est, indent=1) + "\n", snakemake.output[0])
    for model, r in est["models"].items():
        log.info(
            f"{est['case']} {model}: grids {r['grids']}; e_w at St {r['stokes']}: Richardson error "
            f"{r['e_w_error']} (order {r['e_w_order']}); St_c {r['st_c']} -> error {r['st_c_error']:.3g} "
            f"(order {r['st_c_order']:.3g}); {r['failed']} failed collisions; {r['cpu_s']:.1f} s CPU"
        )


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("grid_error", study="fig07_kd_hmu", case="tb_hmu_ss"))
