"""Snakemake script (rule piezoviscous_figures): the Figure 7 and 8 analogues, St_c against viscosity, the
alpha sweep and the two-body film history."""

from _helpers import mock_snakemake, run

from cradle.io.rows import read_json_rows, read_rows_by_case
from cradle.plot.piezoviscous import fig_film_history, fig_st_c_viscosity, fig_three_body_ew, fig_two_body_ew
from cradle.plot.piezoviscous_alpha import fig_alpha_sweep


def main(snakemake, log):
    inp = snakemake.input
    rows, two_body, three_body = (read_json_rows(p) for p in (inp.cases, inp.two_body, inp.three_body))
    simultaneous = read_rows_by_case(inp.simultaneous)
    by_case = {r["case"]: r for r in rows}
    figs = (
        fig_two_body_ew(two_body),
        fig_three_body_ew(three_body, by_case),
        fig_st_c_viscosity(rows, simultaneous, two_body),
        fig_alpha_sweep(rows),
        fig_film_history([t["film_history"] for t in two_body if t.get("film_history")]),
    )
    for fig, path in zip(figs, snakemake.output):
        fig.savefig(path, dpi=130)
        log.info(f"wrote {path}")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("piezoviscous_figures"))
