"""An independent implementation of the series model on a chain of like spheres, for the tests.

Nothing from ``cradle`` is imported: the pair collisions are those of
``tests/independent_model.py`` (written from the paper's equations, roots by ``brentq``), the
chain bookkeeping is written here from the model's statement (docs/chains.md): sweeps from the
striker's end collide each approaching neighbour pair, each repeat from the pair's x0, until no
pair approaches; momentum conserved in every pair collision; a contact is agglomerated when its
last collision agglomerated. No cascade shortcut: the run goes on collision by collision until
every pair still approaching is an agglomerated one closing at below ``REST`` x v0 (then its
e_w is 0 by definition and its state cannot change: it agglomerates at every lower speed).
"""

from __future__ import annotations

from dataclasses import dataclass

from independent_model import collide_pair, load, pair_props

#: Approach speed (relative to v0) below which an agglomerated pair's further collisions are left out.
REST = 1e-11
MAX_COLLISIONS = 50_000


@dataclass(frozen=True)
class ChainOutcome:
    agglomerated: tuple[bool, ...]
    e_w: tuple[float, ...]
    velocities: tuple[float, ...]
    n_collisions: int

    @property
    def partition(self) -> str:
        out = "1"
        for c, a in enumerate(self.agglomerated):
            out += ("" if a else "|") + str(c + 2)
        return out


def chain_of_case(case: str, n: int, raw: dict | None = None):
    """(pair properties, films) of ``n`` like spheres with the three-body case's films: contact 1-2
    the 1-2 film (x0 = x_f = x_max), every other the 2-3 film with its bridge (x_f = x_max = x_excess)."""
    raw = load() if raw is None else raw
    c = raw["cases"]["three_body"][case]
    p = pair_props(raw, c["material"], c["oil"])
    x12 = c["x0_12_um"] * 1e-6
    x23 = c["x0_23_um"] * 1e-6
    xe = c["x_excess_23_um"] * 1e-6
    films = [(x12, x12, x12)] + [(x23, xe, xe)] * (n - 2)
    return p, films


def chain_series(p, films, v0: float, p_gt: float = 5.5e8) -> ChainOutcome:
    n = len(films) + 1
    v = [v0] + [0.0] * (n - 1)
    agg = [False] * (n - 1)
    count = 0
    while True:
        approaching = [k for k in range(n - 1) if v[k] - v[k + 1] > 0.0]
        if all(agg[k] and v[k] - v[k + 1] < REST * v0 for k in approaching):
            break
        for k in range(n - 1):
            rel = v[k] - v[k + 1]
            if not rel > 0.0:
                continue
            x0, x_f, x_max = films[k]
            r = collide_pair(rel, p, x0, x_f, x_max, p_gt)
            vcm = 0.5 * (v[k] + v[k + 1])  # equal masses
            v[k], v[k + 1] = vcm - 0.5 * r.separating_speed, vcm + 0.5 * r.separating_speed
            agg[k] = r.agglomerated
            count += 1
        if count > MAX_COLLISIONS:
            raise RuntimeError(f"chain at {v0} m/s: no end in {MAX_COLLISIONS} collisions")
    e_w = tuple(0.0 if agg[k] else (v[k + 1] - v[k]) / v0 for k in range(n - 1))
    return ChainOutcome(tuple(agg), e_w, tuple(v), count)
