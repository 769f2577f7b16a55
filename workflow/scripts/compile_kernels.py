"""Snakemake script (rule compile_kernels): compile one numba kernel group into the disk cache."""

from _helpers import mock_snakemake, run

from cradle.io.datasets import write_text
from cradle.solvers.compiled.warmup import warm_up


def main(snakemake, log):
    group = snakemake.wildcards.group
    cpu = warm_up(group)
    log.info(f"kernel group {group}: compiled or loaded in {cpu:.1f} s CPU")
    write_text(
        f"group: {group}\nsources_stamp: {snakemake.wildcards.stamp}\ncpu_seconds: {cpu:.2f}\n", snakemake.output[0]
    )


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("compile_kernels", group="closed_form", stamp="0" * 16))
