# Warm-up of the numba kernels (cradle.solvers.compiled.warmup): one job per kernel group compiles it
# into numba's disk cache (or finds it there) before the jobs that run it start, so a cold
# cache is compiled once instead of by every job that starts at the same time. Each marker
# results/compiled/<group>-<stamp>.txt records the CPU seconds taken; <stamp> (common.smk,
# KERNEL_STAMPS) follows the group's sources, so after an edit of them the group is warmed again.
# The highest priority of the workflow: on a cold cache these jobs are the longest (EHD and
# simultaneous groups tens of seconds of CPU) and every computing job waits for one, so they start
# first instead of queueing behind cheap jobs that are ready at the start. A group whose kernels
# call another group's (cradle.solvers.compiled.groups.GROUP_CALLS) waits for that group's marker,
# so those kernels are compiled once, not by two warm-ups at the same time.


rule compile_kernels:
    input:
        called_kernels,
    output:
        f"{RESULTS}/compiled/{{group}}-{{stamp}}.txt",
    log:
        f"{RESULTS}/logs/compiled/{{group}}-{{stamp}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/compiled/{{group}}-{{stamp}}.tsv"
    wildcard_constraints:
        group=names_regex(KERNEL_GROUPS),
        stamp=r"[0-9a-f]{16}",
    priority: 100
    threads: 1
    resources:
        mem_mb=1500,
        runtime=10,
    script:
        "../scripts/compile_kernels.py"
