"""The chains and speeds of the stored chain-series reference (tests/solvers/data/chain_series_reference.npz).

``python tests/chain_reference_cases.py`` rewrites the file from the code as it stands: run it
only to record a reference, never to make a changed kernel pass.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

import cradle
from cradle.physics.chain import Body, ChainCase, Contact, chain_of, striker_chain, uniform_chain
from cradle.solvers.chain_series import chain_series

LIB = cradle.load_library()
PATH = Path(__file__).parent / "solvers" / "data" / "chain_series_reference.npz"
FIELDS = ("final_velocities", "agglomerated", "n_collisions", "first_criterion", "n_rebounds", "capped", "shortcut")


def reference_chains() -> dict[str, tuple[ChainCase, np.ndarray]]:
    """Name -> (chain, striker speeds): uniform chains N = 2 ... 8, a sphere on a wall, unequal
    strikers, and light spheres between heavy ones (N = 4, 5; wet, thin films, long cascades)."""
    three = chain_of(LIB.case("hmu_cs_tk"))
    body, c12, c23 = three.bodies[0], three.contacts[0], three.contacts[1]
    out: dict[str, tuple[ChainCase, np.ndarray]] = {}
    for n in range(2, 9):
        ch = uniform_chain(f"hmu{n}", n, body, c12, c23)
        out[ch.name] = (ch, np.geomspace(0.01, 1e4, 400) * ch.stokes_velocity(0))
    wall = LIB.case("wall_tb_hmu_ss")
    out["wall"] = (wall, np.geomspace(0.01, 1e3, 300) * wall.stokes_velocity(0))
    for r in (0.5, 1.05, 1.25, 2.0):
        ch = striker_chain(LIB.case("hmu_cs_tk"), r)
        out[ch.name] = (ch, np.geomspace(0.01, 1e4, 300) * ch.stokes_velocity(0))
    oil = LIB.oils["silicone_12000cP"]
    cs, ss = LIB.materials["chrome_steel_52100"], LIB.materials["stainless_steel_316"]
    light = {
        "light_middle4": (
            (18.81e-3, cs),
            (2.13e-3, ss),
            (15.5e-3, cs),
            (18.85e-3, ss),
            ((0.84, 350e-6, None), (0.56, 158e-6, None), (0.86, 189e-6, 372e-6)),
        ),
        "light_middle5": (
            (15.17e-3, cs),
            (17.75e-3, cs),
            (2.24e-3, ss),
            (18.28e-3, cs),
            (12.9e-3, ss),
            ((0.45, 173e-6, None), (0.55, 384e-6, 36493e-6), (0.45, 250e-6, None), (0.48, 129e-6, None)),
        ),
    }
    for name, spec in light.items():
        *bodies, films = spec
        B = tuple(Body(str(i + 1), mat, r) for i, (r, mat) in enumerate(bodies))
        C = tuple(Contact((str(i + 1), str(i + 2)), e, oil, x0, xe) for i, (e, x0, xe) in enumerate(films))
        out[name] = (ChainCase(name, B, C), np.geomspace(0.05, 20.0, 200))
    s = body
    on_wall = (Body("1", s.material, s.radius), Body("2", s.material, 0.2 * s.radius), Body("W", s.material, math.inf))
    cw = tuple(Contact((on_wall[i].name, on_wall[i + 1].name), 0.9, oil, 100e-6) for i in range(2))
    out["light_on_wall"] = (ChainCase("light_on_wall", on_wall, cw), np.geomspace(0.05, 20.0, 200))
    return out


def compute() -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {}
    for name, (chain, v) in reference_chains().items():
        r = chain_series(chain, "current", v)
        arrays[f"{name}.velocity"] = v
        for f in FIELDS:
            arrays[f"{name}.{f}"] = np.asarray(getattr(r, f))
    return arrays


if __name__ == "__main__":
    PATH.parent.mkdir(exist_ok=True)
    np.savez_compressed(PATH, **compute())
    print(PATH, PATH.stat().st_size, "bytes")
