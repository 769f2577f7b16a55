"""How a study is split into workflow jobs (the study key ``jobs``), the one-job study, and the
kernel warm-up that runs before the jobs fan out."""

import numpy as np
import pytest
import xarray as xr

from cradle.config.study import (
    SINGLE_JOB_MAX_CPU_S,
    job_spec_of,
    job_specs_of,
    load_studies,
    spec_digest,
)
from cradle.errors import CradleInputError
from cradle.io.datasets import merge_parts, open_dataset, write_dataset
from cradle.io.provenance import PROVENANCE_ATTRS
from cradle.runner.study import run_part, run_study
from cradle.solvers.compiled import groups as kernel_groups
from cradle.solvers.compiled import warmup
from cradle.solvers.registry import kernel_groups_of


def _studies(**study):
    base = {"cases": ["hmu_cs_tk", "lmu_ss_tn"], "models": ["current"], "velocity_m_s": {"values": [0.3, 1.0, 3.0]}}
    return load_studies({"data_dir": "config", "studies": {"s": {**base, **study}}}, base_dir=".")["s"]


def test_a_small_study_is_one_job_and_blocks_or_split_make_parts():
    assert _studies().single_job
    assert not _studies(jobs="split").single_job
    assert not _studies(velocity_blocks=2).single_job  # blocks ask for parts
    assert _studies(jobs="single").single_job


def test_a_study_estimated_above_the_single_job_limit_is_split():
    # the ODE solver at 1e-2 s per lane: 2 cases x 4000 speeds is 80 s, over the limit
    s = _studies(solver="ode", velocity_m_s={"min": 0.3, "max": 3.0, "count": 4000})
    assert 2 * 4000 * 1e-2 > SINGLE_JOB_MAX_CPU_S
    assert not s.single_job
    assert _studies(solver="ode", velocity_m_s={"min": 0.3, "max": 3.0, "count": 100}).single_job


@pytest.mark.parametrize(
    ("study", "message"),
    [
        ({"jobs": "one"}, "studies.s.jobs: must be one of auto, single, split, got 'one'"),
        (
            {"jobs": "single", "velocity_blocks": 2},
            "studies.s.jobs: is 'single', but the study sets 1 p_gt block(s) and 2",
        ),
    ],
)
def test_bad_jobs_values_name_the_key(study, message):
    with pytest.raises(CradleInputError) as exc:
        _studies(**study)
    assert message in str(exc.value)


def test_the_estimate_is_the_solvers_cost_per_lane():
    from cradle.solvers.registry import SOLVERS

    assert all(e.lane_seconds > 0 for e in SOLVERS.values())
    s = _studies(solver="ode", velocity_m_s={"min": 0.3, "max": 3.0, "count": 100})
    assert s.estimated_cpu_s == pytest.approx(2 * 100 * SOLVERS["ode"].lane_seconds)


def test_job_specs_follow_the_study_spec():
    s = _studies(velocity_blocks=2)
    assert job_specs_of(s.spec()) == [s.job_spec(c, 0, j) for c in s.cases for j in range(2)]
    assert job_spec_of(s.spec(), "lmu_ss_tn", 0, 1)["velocity"] == [3.0]
    assert set(job_spec_of(s.spec(), "lmu_ss_tn", 0, 1)["library"]["cases"]["three_body"]) == {"lmu_ss_tn"}


def _without_provenance(ds):
    ds = ds.copy()
    ds.attrs = {k: v for k, v in ds.attrs.items() if k not in PROVENANCE_ATTRS and k != "history"}
    return ds


def test_one_job_gives_the_dataset_of_parts_and_aggregate(tmp_path):
    s = _studies(models=["current", "drg2002"], velocity_blocks=2)
    spec = s.spec()
    one, lines = run_study(spec, tmp_path / "scratch")
    parts = []
    for i, job in enumerate(job_specs_of(spec)):  # what the sweep jobs and the aggregate do
        ds, _ = run_part(job)
        parts.append(open_dataset(write_dataset(ds, tmp_path / f"p{i}.nc")))
    split = merge_parts(parts, spec, [spec_digest(j) for j in job_specs_of(spec)])
    xr.testing.assert_identical(_without_provenance(one), _without_provenance(split))
    assert np.isfinite(one["e_w12"].values).all()
    assert sum(line.startswith("study s, case") for line in lines) == 4


def test_every_solver_maps_to_its_kernel_groups():
    from cradle.solvers.registry import SOLVERS

    for entry in SOLVERS.values():  # every group a solver names exists and has a warm-up
        for method in (None, *dict(entry.method_kernel_groups)):
            assert set(entry.groups(method)) <= set(kernel_groups.GROUP_FILES), entry.name
    assert set(warmup.GROUPS) == set(kernel_groups.GROUP_FILES)
    assert kernel_groups_of(["closed_form", "simultaneous"]) == ["closed_form", "simultaneous"]
    assert kernel_groups_of(["ehd"]) == ["ehd"]
    assert kernel_groups_of(["ode"], {"ode": {"method": "Radau"}}) == []  # scipy's integrators compile nothing
    assert kernel_groups_of(["ode"], {"ode": {"method": "compiled_dopri5"}}) == ["compiled_ode"]
    with pytest.raises(CradleInputError, match="unknown solver 'gpu'"):
        kernel_groups_of(["gpu"])
    with pytest.raises(KeyError, match="unknown kernel group 'gpu'"):
        warmup.warm_up("gpu")


def test_a_group_stamp_follows_its_own_sources_and_the_globals_frozen_into_them():
    for group, files in kernel_groups.GROUP_FILES.items():
        assert files and all(f.is_file() for f in files), group
    # result codes and atmospheric pressure are compiled in as constants
    for group in ("closed_form", "compiled_ode"):
        names = {f.name for f in kernel_groups.GROUP_FILES[group]}
        assert {"base.py", "constants.py"} <= names
    stamps = {g: kernel_groups.group_sources_stamp(g) for g in kernel_groups.GROUP_FILES}
    assert len(set(stamps.values())) == len(stamps)


_SPECIALISATIONS = """
import importlib, sys
import numba
from cradle.solvers.compiled import groups, warmup
warmup.warm_up(sys.argv[1])
root = groups._SOLVERS.parent.parent
for path in groups.GROUP_FILES[sys.argv[2]]:
    module = importlib.import_module(".".join(path.relative_to(root).with_suffix("").parts))
    for name, obj in sorted(vars(module).items()):
        if isinstance(obj, numba.core.registry.CPUDispatcher) and obj.py_func.__module__ == module.__name__:
            for sig in obj.signatures:
                print(module.__name__, name, sig)
"""


def _specialisations(warmed: str, of: str, cache) -> set[str]:
    """The specialisations of group ``of``'s kernels that warming ``warmed`` alone compiles, in a
    fresh interpreter on an empty numba cache (a cached caller would not type its callees)."""
    import os
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-c", _SPECIALISATIONS, warmed, of],
        env=dict(os.environ, NUMBA_CACHE_DIR=str(cache)),
        capture_output=True,
        text=True,
        check=True,
    )
    return set(proc.stdout.splitlines())


@pytest.mark.slow  # compiles three kernel groups from an empty cache (a minute of CPU)
def test_a_group_that_calls_another_compiles_specialisations_that_one_compiles(tmp_path):
    """Warming a group that calls another's kernels compiles some that the called group's own
    warm-up compiles too: the workflow's order (the called group first) compiles those once."""
    assert kernel_groups.GROUP_CALLS, "no group calls another"
    own: dict[str, set[str]] = {}  # each called group's own, from its own empty cache
    for group, called in kernel_groups.GROUP_CALLS.items():
        assert group in kernel_groups.GROUP_FILES and set(called) <= set(kernel_groups.GROUP_FILES)
        assert group not in called
        for other in called:
            if other not in own:
                own[other] = _specialisations(other, other, tmp_path / other)
            shared = _specialisations(group, other, tmp_path / group) & own[other]
            assert shared, f"{group} compiles no specialisation of {other}'s kernels that {other} compiles"


def test_warming_the_ehd_group_covers_the_energy_bound_of_a_stalled_approach():
    """A stalled approach's rebound bound calls the films' energy from Python: the warm-up meets
    one, so the study jobs that do find that kernel in the cache instead of compiling it."""
    import subprocess
    import sys

    code = (
        "from cradle.solvers.compiled.warmup import warm_up\n"
        "import cradle.solvers.ehd.films as kf\n"
        "warm_up('ehd')\n"
        "print(len(kf.event_value.signatures))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert int(out.split()[-1]) == 1


def test_warming_the_closed_form_compiles_what_a_study_job_then_loads():
    from cradle.solvers.closed_form import kernel as k
    from cradle.solvers.closed_form import series_kernel

    warmup.warm_up("closed_form")
    drivers = (series_kernel._series_blocks, k._pair_blocks)
    assert [len(d.signatures) for d in drivers] == [1, 1]  # one specialisation serves every batch
    _studies()  # a study's jobs run the same specialisations: nothing new is compiled
    run_part(job_specs_of(_studies(velocity_m_s={"min": 0.3, "max": 3.0, "count": 3 * k.PARALLEL_MIN_LANES}).spec())[0])
    run_part(job_specs_of(_studies().spec())[0])
    assert [len(d.signatures) for d in drivers] == [1, 1]
