"""The runs of the simultaneous model whose every output tests/solvers/test_simultaneous_regression.py
compares with the stored results (tests/solvers/data/simultaneous_reference.npz, written by
tools/make_simultaneous_reference.py).

The lanes: the bench's two cases (hmu_cs_tk, lmu_cs_tn) over the bench's speed range; every
three-body case of the library under the simultaneous model at the default p_gt, with one p_gt
per lane, and under the paper's criteria; the tight settings on a few lanes; a five-ball cradle
of each case; the two-body reduction (compiled and scipy's Radau); scipy's Radau and LSODA on the
three-body model; runs stopped at the event cap and at the step limit. Every array of each result
is stored (not the CPU times).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator

import numpy as np

import cradle
from cradle.physics.chain import cradle_chain
from cradle.physics.models import build_pairs, build_two_body_pair, criteria_for, get_model
from cradle.solvers.simultaneous.model import (
    SimultaneousOptions,
    simultaneous,
    simultaneous_pair,
    simultaneous_three_body,
)

#: fields that are timings, not results
TIMINGS = ("cpu_time", "wall_time_s")
#: the stored file's entry (no ":") naming the libraries that computed it, as JSON
ENVIRONMENT_KEY = "environment"
TIGHT = SimultaneousOptions(rtol=1e-10, agglomeration_threshold=1e-9)


def arrays(result) -> dict[str, np.ndarray]:
    """Every array (and list of messages) of a result dataclass, by field name."""
    out = {}
    for f in dataclasses.fields(result):
        v = getattr(result, f.name)
        if f.name in TIMINGS:
            continue
        if isinstance(v, list):
            out[f.name] = np.array([str(x) for x in v], dtype=str)
        elif isinstance(v, np.ndarray):
            out[f.name] = v
    return out


def runs() -> Iterator[tuple[str, object]]:
    """(tag, result) of every reference run, in a fixed order."""
    lib = cradle.load_library()
    sim = get_model("simultaneous")
    for name in ("hmu_cs_tk", "lmu_cs_tn"):
        c = lib.case(name)
        q12, q23 = build_pairs(c, sim)
        yield f"bench/{name}", simultaneous(q12, q23, sim, np.linspace(0.01, 5.5, 60), masses=c.particle_masses)
    for name in lib.three_body_cases:
        c = lib.case(name)
        q12, q23 = build_pairs(c, sim)
        v = np.geomspace(0.3, 300.0, 8) * q12.stokes_velocity
        yield f"table2/{name}", simultaneous(q12, q23, sim, v, masses=c.particle_masses)
        p_gt = np.geomspace(5e7, 4e8, v.size)
        yield f"p_gt/{name}", simultaneous(q12, q23, sim, v, p_gt=p_gt, masses=c.particle_masses)
        yield f"current/{name}", simultaneous_three_body(c, "current", v)
        yield f"tight/{name}", simultaneous(q12, q23, sim, v[::3], options=TIGHT, masses=c.particle_masses)
        yield f"cradle5/{name}", cradle.collide(cradle_chain(c, 5), "simultaneous", v[::2])
    pair = build_two_body_pair(lib.case("tb_hmu_ss"), sim)
    crit = criteria_for(pair, sim, 1.8e8)
    v = np.geomspace(0.3, 30.0, 8) * pair.stokes_velocity
    yield "pair/compiled", simultaneous_pair(pair, crit, v)
    yield "pair/Radau", simultaneous_pair(pair, crit, v[::2], SimultaneousOptions(method="Radau"))
    c = lib.case("hmu_cs_tk")
    q12, q23 = build_pairs(c, sim)
    for method in ("Radau", "LSODA"):
        opt = SimultaneousOptions(method=method)
        yield (
            f"scipy/{method}",
            simultaneous(q12, q23, sim, np.linspace(0.05, 5.0, 4), options=opt, masses=c.particle_masses),
        )
    for tag, opt in (("capped", SimultaneousOptions(max_events=3)), ("step_limit", SimultaneousOptions(max_steps=50))):
        yield tag, simultaneous(q12, q23, sim, [0.5, 2.0], options=opt, masses=c.particle_masses)
