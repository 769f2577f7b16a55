# Study sweeps. A small study (`Study.single_job`, the study key `jobs`) is one job (rule
# study); a larger one is one job per (case, p_gt block, velocity block) and an aggregate.
# Then the Table 2 outputs of studies with `table: true`. A study with a model solved on a
# grid (the formal EHD solver) also gets one grid-error job per case, whose Richardson
# estimates the study or aggregate job writes into the dataset's attributes.

SINGLE_JOB_STUDIES_RE = names_regex(n for n in STUDIES if STUDIES[n].single_job)
SPLIT_STUDIES_RE = names_regex(n for n in STUDIES if not STUDIES[n].single_job)
GRID_ERROR_STUDIES_RE = names_regex(n for n in STUDIES if grid_error_models(STUDIES[n]))
# Every computing rule below also takes the stale inputs of its own output (common.smk,
# stale_inputs): an existing output that records another spec is rebuilt whatever
# --rerun-triggers says; one that cannot be read is refused, named.


rule grid_error:
    input:
        kernels=study_kernels,
        stale=grid_error_stale_inputs,
    output:
        f"{RESULTS}/{{study}}/grid_error/{{case}}.json",
    log:
        f"{RESULTS}/logs/{{study}}/grid_error_{{case}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{study}}/grid_error_{{case}}.tsv"
    wildcard_constraints:
        study=GRID_ERROR_STUDIES_RE,
        case=r"[A-Za-z0-9][A-Za-z0-9_.\-]*",
    priority: 10  # on the longest path of a cold run (EHD compile, grid error, study, Figure 7)
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        spec=grid_error_job_spec,
    script:
        "../scripts/grid_error.py"


rule study:
    input:
        kernels=study_kernels,
        grid_error=study_grid_error,
        stale=dataset_stale_inputs,
    output:
        f"{RESULTS}/{{study}}.nc",
    log:
        f"{RESULTS}/logs/{{study}}/study.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{study}}/study.tsv"
    wildcard_constraints:
        study=SINGLE_JOB_STUDIES_RE,
    threads: 1
    resources:
        # every part computed here (one part's work space), then all merged at once
        mem_mb=lambda wildcards: STUDIES[wildcards.study].aggregate_mem_mb()
        + STUDIES[wildcards.study].job_mem_mb(),
        runtime=lambda wildcards: STUDIES[wildcards.study].single_job_runtime_min(),
    params:
        spec=study_spec,
        derived=study_derived,
    script:
        "../scripts/study.py"


rule sweep:
    input:
        kernels=study_kernels,
        stale=part_stale_inputs,
    output:
        f"{RESULTS}/{{study}}/parts/{{case}}/p{{pblock}}_v{{vblock}}.nc",
    log:
        f"{RESULTS}/logs/{{study}}/{{case}}/p{{pblock}}_v{{vblock}}.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{study}}/{{case}}/p{{pblock}}_v{{vblock}}.tsv"
    wildcard_constraints:
        study=SPLIT_STUDIES_RE,
        case=r"[A-Za-z0-9][A-Za-z0-9_.\-]*",
        pblock=r"[0-9][0-9]*",
        vblock=r"[0-9][0-9]*",
    threads: 1
    resources:
        mem_mb=lambda wildcards: STUDIES[wildcards.study].job_mem_mb(),  # follows the job's lane count
        runtime=30,
    params:
        spec=study_job_spec,
    script:
        "../scripts/sweep.py"


rule aggregate:
    input:
        parts=study_parts,
        grid_error=study_grid_error,
        stale=dataset_stale_inputs,
    output:
        f"{RESULTS}/{{study}}.nc",
    log:
        f"{RESULTS}/logs/{{study}}/aggregate.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{study}}/aggregate.tsv"
    wildcard_constraints:
        study=SPLIT_STUDIES_RE,
    threads: 1
    resources:
        mem_mb=lambda wildcards: STUDIES[wildcards.study].aggregate_mem_mb(),
        runtime=10,
    params:
        spec=study_spec,
        digests=study_job_digests,
        derived=study_derived,
    script:
        "../scripts/aggregate.py"


rule table2:
    input:
        f"{RESULTS}/{{study}}.nc",
    output:
        csv=f"{RESULTS}/{{study}}.csv",
        md=f"{RESULTS}/{{study}}.md",
    log:
        f"{RESULTS}/logs/{{study}}/table2.log",
    benchmark:
        f"{RESULTS}/benchmarks/{{study}}/table2.tsv"
    wildcard_constraints:
        study=TABLE_STUDIES_RE,
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/table2.py"


for _name, _study in STUDIES.studies.items():
    if _study.default:
        DEFAULT_TARGETS.append(_study.dataset_path(RESULTS))
        if _study.table:
            DEFAULT_TARGETS += [f"{RESULTS}/{_name}.csv", f"{RESULTS}/{_name}.md"]
