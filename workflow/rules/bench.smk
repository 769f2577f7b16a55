# `cradle bench` (cradle/bench/) as a named target: `snakemake -c2 bench` writes its lines to
# results/bench.txt, which the docs' performance page shows (docs/gen_results.py). Not a default
# target: it takes minutes and wants a quiet machine (every core of a local run).
rule bench:
    input:
        kernels(*KERNEL_GROUPS),
    output:
        f"{RESULTS}/bench.txt",
    log:
        f"{RESULTS}/logs/benchmarks/bench.log",
    benchmark:
        f"{RESULTS}/benchmarks/bench.tsv"
    threads: benchmark_threads
    resources:
        mem_mb=4000,
        runtime=30,
    shell:
        "python -m cradle bench > {output} 2> {log}"
