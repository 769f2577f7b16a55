"""Generate the result pages of the docs site from the files the workflow wrote.

Run by mkdocs-gen-files at every ``mkdocs build`` (see ``mkdocs.yml``), or standalone::

    python docs/gen_results.py OUTDIR        # write the pages into OUTDIR

The results directory is ``$CRADLE_RESULTS`` (default ``results``, relative to the repository
root). Nothing on these pages is typed: the tables and reports are the workflow's own Markdown
files, the figures its PNG files, and the provenance line is read from the dataset attributes.
A product that is not there is listed as missing, with the command that builds it.

Pages written: ``results/index.md`` (Table 2 and its extensions, the figures),
``results/reproduction.md`` (the reproduction report), ``results/performance.md`` (the
``cradle bench`` lines of ``results/bench.txt`` and the timed default run of
``results/default_run.txt``, against the performance targets), ``results/ehd.md`` (the formal
EHD models: kd2006 e_w, St_c and their discretisation error, read from the datasets that hold
them; the ehd-pv table and claim when that target was built) and ``changelog.md`` (CHANGELOG.md).
"""

from __future__ import annotations

import os
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: (title, path under the results directory, what it is) of every table on the Results page.
TABLES = [
    ("Table 2", "table2.md", "the paper's eight three-body cases under the current model"),
    (
        "Table 2, extended",
        "table2_extended.md",
        "robustness over the uncertain inputs and the simultaneous model's sequence and St_c",
    ),
    ("Table 2, robustness", "table2_robustness.md", "outcome bands over the paper's input ranges"),
    ("Table 2, simultaneous model", "table2_simultaneous.md", "series against simultaneous three-body model"),
    (
        "Calibration",
        "calibration.md",
        "the p_gt and x_0,2-3 region in which each case's observed sequence is reproduced",
    ),
]

#: (title, path under the results directory) of every figure on the Results page.
FIGURES = [
    ("Figure 5: e_w against St with and without the liquid bridge", "figures/fig05.png"),
    ("Figure 6: regime map, final 2-3 gap against St", "figures/fig06.png"),
    ("Figure 7: two-body collisions, three models", "figures/fig07.png"),
    ("Figure 8: modified DRG against the current model", "figures/fig08.png"),
    ("Figure 9: regime map, glass-transition pressure against St", "figures/fig09.png"),
    ("Figure 10: effect of oil viscosity", "figures/fig10.png"),
    ("Figure 11: effect of particle material", "figures/fig11.png"),
    ("Figure 12: effect of oil-layer thickness", "figures/fig12.png"),
    ("Uncertainty: robust and ambiguous outcome bands", "uncertainty/table2.png"),
    ("Simultaneous model: e_w against St", "simultaneous/simultaneous_ew.png"),
    ("Work-precision of the time integrators (series model)", "figures/work_precision.png"),
    ("Work-precision of the simultaneous model's integrator", "simultaneous/work_precision.png"),
    ("Calibration: the region that reproduces each observed sequence", "figures/calibration.png"),
]

BUILD_HINT = "`snakemake -c2` (the default run) builds it"
PIEZOVISCOUS_HINT = "`snakemake -c2 piezoviscous` (not part of the default run) builds it"

#: (title, path under the results directory, what it is) of the ehd-pv products on the EHD page.
EHD_PV_FIGURES = [
    (
        "The piezoviscous St_c shift: film history just above the ehd-pv St_c, beside kd2006",
        "piezoviscous/film_history.png",
    ),
    ("The inverse question: outcome along St against alpha, per Table 2 case", "piezoviscous/alpha_sweep.png"),
    (
        "St_c against viscosity, every model (ehd-pv: outcome changes on grid refinement ringed)",
        "piezoviscous/st_c_viscosity.png",
    ),
]

EHD_PV_TABLES = [
    (
        "Table 2, model ehd-pv",
        "piezoviscous/table2_ehd_pv.md",
        "the piezoviscous EHD model's sequences and St_c per Table 2 case, beside the experiment",
    ),
    ("Claim 13", "piezoviscous/claim13.md", "the piezoviscous model against the experiments, decided from its run"),
    (
        "The alpha sweep",
        "piezoviscous/alpha_sweep.md",
        "in-range sequence and St_c of every case at each swept pressure-viscosity coefficient",
    ),
    (
        "What sets St_c,2-3 < St_c,1-2",
        "piezoviscous/order.md",
        "the three-body EHD model with both films at once, without the bridge liquid, and the films one at a time",
    ),
]

#: Performance targets of this project on the reference machine (2 cores, on which the
#: single-core workload of cradle.machine_reference takes REFERENCE_MACHINE_S): bench line ->
#: (comparison, value). A time measured on another machine is judged after scaling it by
#: REFERENCE_MACHINE_S / machine_reference_s of the same run; ratios (unit x) are not scaled.
PERFORMANCE_TARGETS = {
    "regime_map_1000x1000_s": ("<=", 0.3),
    "three_body_closed_form_per_point_us": ("<=", 0.3),
    "speedup_closed_form_vs_best_peer": (">=", 30.0),
    "simultaneous_per_collision_ms": ("<=", 0.8),
    "ehd_per_collision_s": ("<=", 0.04),
    "ehd_pv_per_collision_s": ("<=", 1.0),
    "ehd_pv_three_body_per_collision_s": ("<=", 0.25),
    "default_run_cold_wall_s": ("<=", 90.0),
    "default_run_warm_wall_s": ("<=", 60.0),
    "default_run_warm_cpu_s": ("<=", 100.0),
    "chain_n5_lanes_per_s": (">=", 1e6),
    "simultaneous_chain_n5_ms_per_collision": ("<=", 5.0),
}
#: machine_reference_s on the reference machine (cradle.machine_reference.REFERENCE_MACHINE_S).
REFERENCE_MACHINE_S = 0.15
#: Seconds per unit of the time units the bench prints.
TIME_UNITS = {"s": 1.0, "ms": 1e-3, "us": 1e-6}
#: Units of rates (per second): on a slower machine a rate is lower, so it is scaled the other way.
RATE_UNITS = {"1/s"}
#: (file under the results directory, what makes it) of the performance page's sources.
PERFORMANCE_SOURCES = [
    ("bench.txt", "`snakemake -c2 bench` (runs `cradle bench`; minutes, on a quiet machine)"),
    (
        "default_run.txt",
        "`python tools/time_default_run.py --output results/default_run.txt` (and `--warm` for a warm numba cache)",
    ),
]


def bench_lines(text: str) -> tuple[list[tuple[str, str, str]], list[str]]:
    """(name, value, unit) of every ``NAME VALUE UNIT`` line, and the ``#`` notes, in order."""
    figures, notes = [], []
    for line in text.splitlines():
        line = line.strip()
        if not line:
            continue
        if line.startswith("#"):
            notes.append(line.lstrip("# "))
            continue
        parts = line.split()
        if len(parts) == 3 and _is_number(parts[1]):
            figures.append((parts[0], parts[1], parts[2]))
        else:
            notes.append(line)
    return figures, notes


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


#: Lines that are CPU times (the rest are wall times): scaled by machine_reference_cpu_s.
CPU_TIME_LINES = {
    "ehd_per_collision_s",
    "ehd_pv_per_collision_s",
    "ehd_pv_three_body_per_collision_s",
    "simultaneous_per_collision_ms",
    "ehd_compile_or_load_s",
}


def is_cpu_time(name: str) -> bool:
    return name in CPU_TIME_LINES or "cpu" in name


def machine_reference(figures: list[tuple[str, str, str]], cpu: bool = False) -> float:
    """Mean machine_reference_s (``cpu``: machine_reference_cpu_s) of a measurement file (start
    and end), NaN if it has none."""
    names = (
        ("machine_reference_cpu_s", "machine_reference_cpu_at_end_s")
        if cpu
        else ("machine_reference_s", "machine_reference_at_end_s")
    )
    vals = [float(v) for n, v, _ in figures if n in names]
    vals = [v for v in vals if v == v and v > 0]
    return sum(vals) / len(vals) if vals else float("nan")


def _target_cell(name: str, value: str, unit: str = "", reference_s: float = REFERENCE_MACHINE_S) -> str:
    """The target and whether it is met, a time scaled to the reference machine first
    (``reference_s``: machine_reference_s of the run; NaN: the time cannot be judged)."""
    if name not in PERFORMANCE_TARGETS:
        return ""
    op, goal = PERFORMANCE_TARGETS[name]
    try:
        v = float(value)
    except ValueError:
        return f"{op} {goal:g}: undecided"
    if v != v:  # NaN: not measured
        return f"{op} {goal:g}: undecided (not measured)"
    timed = unit in TIME_UNITS or unit in RATE_UNITS
    if timed:
        if not reference_s == reference_s:
            return f"{op} {goal:g}: undecided (no machine_reference_s in this run)"
        v *= REFERENCE_MACHINE_S / reference_s if unit in TIME_UNITS else reference_s / REFERENCE_MACHINE_S
    met = v <= goal if op == "<=" else v >= goal
    scaled = f" ({v:.3g} on the reference machine)" if timed and reference_s != REFERENCE_MACHINE_S else ""
    return f"{op} {goal:g}: {'met' if met else 'missed'}{scaled}"


def _multiple(value: str, unit: str, reference_s: float) -> str:
    """A time as a multiple of machine_reference_s ('' for other units)."""
    if unit not in TIME_UNITS or not reference_s == reference_s:
        return ""
    try:
        v = float(value) * TIME_UNITS[unit] / reference_s
    except ValueError:
        return ""
    return "" if v != v else f"{v:.4g}"


def performance_page(results: Path) -> tuple[str, list[str]]:
    """The performance page (Markdown) and the sources missing from ``results``."""
    missing = []
    lines = [
        "# Measured performance",
        "",
        "Generated by `docs/gen_results.py` from the measurement files under `results/` when this",
        "site was built; nothing here is typed. What each line measures, and why, is on",
        "[Performance](../performance.md). Wall times depend on the load of the machine; each file",
        "says the load it was measured under. Each file also holds `machine_reference_s`, a fixed",
        "single-core workload timed at its start and end (`cradle.machine_reference`), and the CPU",
        "time of the same runs, `machine_reference_cpu_s`: every time is shown also as a multiple of",
        "the mean of the two figures of its kind (CPU times of the CPU figure, wall times of the",
        f"wall figure), and the targets, set on a machine on which the workload takes {REFERENCE_MACHINE_S:g} s,",
        f"are judged on the time scaled to that machine (time x {REFERENCE_MACHINE_S:g} s / reference).",
        "",
    ]
    for rel, how in PERFORMANCE_SOURCES:
        lines += [f"## `results/{rel}`", ""]
        src = results / rel
        if not src.is_file():
            missing.append(rel)
            lines += [f"Not in this build: {how} writes it.", ""]
            continue
        figures, notes = bench_lines(src.read_text(encoding="utf-8"))
        wall_ref, cpu_ref = machine_reference(figures), machine_reference(figures, cpu=True)
        lines += [
            "| line | value | unit | x machine reference | target (reference machine, 2 cores) |",
            "|---|---|---|---|---|",
        ]
        for n, v, u in figures:
            ref = cpu_ref if is_cpu_time(n) else wall_ref
            lines.append(f"| `{n}` | {v} | {u} | {_multiple(v, u, ref)} | {_target_cell(n, v, u, ref)} |")
        lines.append("")
        if notes:
            lines += ["Notes printed with it:", ""] + [f"* {note}" for note in notes] + [""]
    return "\n".join(lines), missing


_LINK = re.compile(r"(!?)\[([^\]]*)\]\(([^)\s]+)\)")


def results_dir() -> Path:
    d = Path(os.environ.get("CRADLE_RESULTS", "results"))
    return d if d.is_absolute() else ROOT / d


def demote(markdown: str, levels: int) -> str:
    """Shift every ATX heading down by ``levels`` so an included file nests under a page heading."""
    out, fenced = [], False
    for line in markdown.splitlines():
        if line.lstrip().startswith(("```", "~~~")):
            fenced = not fenced
        if not fenced and re.match(r"#{1,6} ", line):
            line = "#" * levels + line
        out.append(line)
    return "\n".join(out) + "\n"


def fix_links(markdown: str, source: Path, results: Path, copied: set[str], page_dir: str) -> str:
    """Keep links that point at files this build copies; turn other relative links into code.

    ``source`` is the included file, ``page_dir`` the directory (under ``results/``) of the page
    that includes it. External links (with a scheme) and anchors are kept as they are.
    """

    def repl(m: re.Match) -> str:
        bang, text, target = m.groups()
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
            return m.group(0)
        path, _, anchor = target.partition("#")
        resolved = (source.parent / path).resolve()
        try:
            rel = resolved.relative_to(results.resolve()).as_posix()
        except ValueError:
            rel = None
        if rel is not None and rel in copied:
            depth = len(Path(page_dir).parts)
            new = "../" * depth + rel + (f"#{anchor}" if anchor else "")
            return f"{bang}[{text}]({new})"
        return f"{text} (`{target}`)" if text and text != target else f"`{target}`"

    return _LINK.sub(repl, markdown)


def provenance(results: Path) -> str:
    """One line naming what the results were built from, read from a dataset's attributes."""
    for name in ("table2.nc", "fig_threebody.nc", "simultaneous.nc"):
        path = results / name
        if path.is_file():
            import netCDF4

            with netCDF4.Dataset(path) as nc:
                attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
            parts = [f"`{name}`"]
            for key in ("cradle_version", "cradle_git_commit", "git_commit"):
                if key in attrs:
                    parts.append(f"{key.replace('_', ' ')} {attrs[key]}")
            if "study_description" in attrs:
                parts.append(f"study: {attrs['study_description']}")
            if "history" in attrs:
                parts.append(f"history: {str(attrs['history']).splitlines()[0]}")
            return "; ".join(parts)
    return "no dataset found"


def _attrs_and_ew(path: Path) -> tuple[dict, dict]:
    """A dataset's global attributes and, for a two-body dataset with grid-error estimates, its
    (St, e_w, flagged) lanes per (case, model)."""
    import netCDF4
    import numpy as np

    with netCDF4.Dataset(path) as nc:
        attrs = {k: nc.getncattr(k) for k in nc.ncattrs()}
        lanes = {}
        if "grid_error" in attrs and all(v in nc.variables for v in ("case", "model", "stokes", "e_w", "flagged")):
            cases = [str(c) for c in nc["case"][:]]
            models = [str(m) for m in nc["model"][:]]
            st = np.asarray(nc["stokes"][:])
            ew = np.asarray(nc["e_w"][:])  # case, model, p_gt, velocity
            flagged = np.asarray(nc["flagged"][:])
            for i, c in enumerate(cases):
                for j, m in enumerate(models):
                    lanes[(c, m)] = (st[i], ew[i, j, 0], flagged[i, j, 0])
    return attrs, lanes


def _g(x, digits: int = 4) -> str:
    import math

    return "n/a" if x is None or not math.isfinite(float(x)) else f"{float(x):.{digits}g}"


def _range(asymptotic) -> str:
    return "asymptotic" if asymptotic else "not asymptotic"


#: Film measures of the grid studies, as the page names them (the last is no physical result).
FILM_MEASURE_NAMES = {
    "peak_force_N": ("peak film force", "N"),
    "mean_contact_pressure_Pa": ("largest mean contact pressure", "Pa"),
    "central_gap_m": ("smallest central film thickness", "m"),
    "frozen_radius_m": ("largest frozen-film radius (viscosity > 1000 mu0)", "m"),
    "grid_peak_pressure_Pa": ("largest nodal pressure (grid diagnostic, not a result)", "Pa"),
}


def _film_measures_table(est: dict) -> list[str]:
    """The film measures of one grid study per St and grid, with observed order and verdict."""
    film = est.get("film_measures") or {}
    if not film:
        return []
    g = est["grids"]
    lines = [
        (
            f"Film measures on {g[0]} / {g[1]} / {g[2]} cells (each the extreme over the accepted steps). The "
            "largest nodal pressure sits in the axis cell once the film centre freezes and grows with the grid: "
            "it is shown as the grid diagnostic it is, never as a result; the mean contact pressure "
            "(force over the contact area from two pressure moments) is the converged pressure."
        ),
        "",
        f"| quantity | St | {g[0]} | {g[1]} | {g[2]} | p | range | error of the {g[1]}-cell value |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for key, (name, unit) in FILM_MEASURE_NAMES.items():
        if key not in film:
            continue
        m = film[key]
        for k, st in enumerate(est["stokes"]):
            vals = [m["values"][n][k] for n in range(3)]
            lines.append(
                f"| {name} [{unit}] | {_g(st, 3)} | "
                + " | ".join(_g(v, 5) for v in vals)
                + f" | {_g(m['order'][k], 3)} | {_range(m['asymptotic'][k])} | {_g(m['error'][k], 2)} |"
            )
    return lines + [""]


def grid_error_page(results: Path, model: str = "kd2006") -> tuple[list[str], list[str]]:
    """The ``model`` part of the EHD page from every dataset with grid-refinement estimates.

    Returns (Markdown lines, the datasets read). Everything is read from the files: e_w of the
    lanes, and the ``grid_error`` attribute (JSON) that the workflow's grid-error jobs wrote.
    """
    import json
    import math

    lines, used = [], []
    for path in sorted(results.glob("*.nc")):
        attrs, lanes = _attrs_and_ew(path)
        if "grid_error" not in attrs:
            continue
        used.append(path.name)
        method = attrs.get("grid_error_method", "")
        for est in json.loads(attrs["grid_error"]):
            if est["model"] != model:
                continue
            case, g = est["case"], est["grids"]
            lines += [f"### {case}, model {model} (`results/{path.name}`)", ""]
            st, ew, flagged = lanes.get((case, model), ((), (), ()))
            worst = max((e for e in est["e_w_error"] if math.isfinite(e)), default=math.nan)
            lines += [
                (
                    f"e_w on the {g[1]}-cell grid of the results, with the largest estimated discretisation "
                    f"error of e_w ({_g(worst, 2)}, over the St of the table below):"
                ),
                "",
            ]
            lines += [
                "| St | " + " | ".join(_g(x) for x in st) + " |",
                "|---|" + "---|" * len(st),
                "| e_w | " + " | ".join(_g(x) + (" (flagged)" if f else "") for x, f in zip(ew, flagged)) + " |",
                "",
            ]
            lines += [
                (
                    f"Grid refinement ({g[0]} / {g[1]} / {g[2]} cells): observed order p and the error of the "
                    f"{g[1]}-cell value. Richardson's estimate is used only where the differences shrink "
                    "monotonically and p lies near the scheme's formal order (column 'range': asymptotic); "
                    "elsewhere the row says 'not asymptotic' and the error given is the largest difference "
                    "between neighbouring grids, an estimate and not a bound (p n/a: the differences do not "
                    "shrink monotonically)."
                ),
                "",
            ]
            lines += [
                f"| quantity | {g[0]} | {g[1]} | {g[2]} | p | range | error of the {g[1]}-cell value |",
                "|---|---|---|---|---|---|---|",
            ]
            for k, s_ in enumerate(est["stokes"]):
                vals = [est["e_w"][n][k] for n in range(3)]
                lines.append(
                    f"| e_w(St {_g(s_, 3)}) | "
                    + " | ".join(f"{v:.6f}" for v in vals)
                    + f" | {_g(est['e_w_order'][k], 3)} | {_range(est['e_w_asymptotic'][k])} "
                    f"| {_g(est['e_w_error'][k], 2)} |"
                )
            lines.append(
                "| St_c | "
                + " | ".join(f"{v:.5f}" for v in est["st_c"])
                + f" | {_g(est['st_c_order'], 3)} | {_range(est['st_c_asymptotic'])} "
                f"| {_g(est['st_c_error'], 2)} |"
            )
            lines += [
                "",
                (
                    f"St_c bisected to {est['st_c_rtol']:g} relative on each grid; {est['failed']} "
                    f"collisions of the estimate did not end with status ok; {est['cpu_s']:.1f} s of CPU."
                ),
                "",
            ]
            lines += _film_measures_table(est)
        if method:
            lines += [f"Method: {method}.", ""]
    return lines, used


def ehd_page(results: Path, copied: set[str]) -> tuple[str, list[str]]:
    """The EHD results page and the products it found missing."""
    missing: list[str] = []
    lines = [
        "# Formal EHD models: results and discretisation error",
        "",
        (
            "Generated by `docs/gen_results.py` from the workflow's files when this site was built; nothing here "
            "is typed by hand. The models are described on [Formal EHD model](../ehd.md) and "
            "[Piezoviscous EHD model](../ehd_pv.md)."
        ),
        "",
        "## Model kd2006 (Figure 7 cases)",
        "",
    ]
    body, _ = grid_error_page(results)
    if body:
        lines += body
    else:
        missing.append("kd2006 datasets with grid_error attributes")
        lines += [f"No dataset with kd2006 results in this build: {BUILD_HINT}.", ""]
    lines += ["## Model ehd-pv", ""]
    pv_body, _ = grid_error_page(results, "ehd-pv")
    if pv_body:
        lines += ["### Two-body grid refinement (`results/piezoviscous.nc`)", ""] + [
            x.replace("### ", "#### ", 1) if x.startswith("### ") else x for x in pv_body
        ]
    else:
        lines += [f"Two-body ehd-pv grid refinement not in this build: {PIEZOVISCOUS_HINT}.", ""]
    for title, rel, what in EHD_PV_TABLES:
        lines += [f"### {title}", "", f"`results/{rel}`: {what}.", ""]
        src = results / rel
        if src.is_file():
            lines.append(demote(fix_links(src.read_text(encoding="utf-8"), src, results, copied, "results"), 3))
        else:
            lines += [f"Not in this build: {PIEZOVISCOUS_HINT}.", ""]
    for title, rel in EHD_PV_FIGURES:
        lines += [f"### {title}", ""]
        lines += (
            [f"![{title}]({rel})", "", f"`results/{rel}`", ""]
            if rel in copied
            else [f"Not in this build: {PIEZOVISCOUS_HINT}.", ""]
        )
    return "\n".join(lines), missing


def generate(write, results: Path) -> list[str]:
    """Write every page through ``write(path, text_or_bytes)``; return the missing products."""
    missing: list[str] = []
    copied: set[str] = set()
    for _, rel in FIGURES + EHD_PV_FIGURES:
        src = results / rel
        if src.is_file():
            write(f"results/{rel}", src.read_bytes())
            copied.add(rel)

    lines = [
        "# Results",
        "",
        "Generated by `docs/gen_results.py` from the files of one workflow run when this site was",
        "built; nothing here is typed by hand.",
        "",
        f"Built from `{results.relative_to(ROOT) if results.is_relative_to(ROOT) else results}`: "
        f"{provenance(results)}.",
        "",
        "The datasets behind these tables and figures are described on [Datasets](../datasets.md);",
        "the paper's claims, decided from the same run, on [Reproduction report](reproduction.md).",
        "",
    ]
    for title, rel, what in TABLES:
        lines += [f"## {title}", "", f"`results/{rel}`: {what}.", ""]
        src = results / rel
        if src.is_file():
            text = fix_links(src.read_text(encoding="utf-8"), src, results, copied, "results")
            lines.append(demote(text, 2))
        else:
            missing.append(rel)
            lines += [f"Not in this build: {BUILD_HINT}.", ""]
    lines += ["## Figures", ""]
    for title, rel in FIGURES:
        lines += [f"### {title}", ""]
        if rel in copied:
            lines += [f"![{title}]({rel})", "", f"`results/{rel}`", ""]
        else:
            missing.append(rel)
            lines += [f"`results/{rel}`: not in this build: {BUILD_HINT}.", ""]
    write("results/index.md", "\n".join(lines))

    report = results / "reproduction.md"
    page = ["# Reproduction report", "", "`results/reproduction.md` of the run this site was built from.", ""]
    if report.is_file():
        text = fix_links(report.read_text(encoding="utf-8"), report, results, copied, "results")
        page.append(demote(text, 1))
    else:
        missing.append("reproduction.md")
        page += [f"Not in this build: {BUILD_HINT}.", ""]
    write("results/reproduction.md", "\n".join(page))

    perf, perf_missing = performance_page(results)
    write("results/performance.md", perf)
    missing += perf_missing

    text, ehd_missing = ehd_page(results, copied)
    missing += ehd_missing
    write("results/ehd.md", text)

    write("changelog.md", (ROOT / "CHANGELOG.md").read_text(encoding="utf-8"))
    return missing


def _gen_files_writer():
    import mkdocs_gen_files

    def write(path: str, data) -> None:
        mode = "wb" if isinstance(data, bytes) else "w"
        with mkdocs_gen_files.open(path, mode) as f:
            f.write(data)

    return write


def _dir_writer(out: Path):
    def write(path: str, data) -> None:
        target = out / path
        target.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(data, bytes):
            target.write_bytes(data)
        else:
            target.write_text(data, encoding="utf-8")

    return write


def _report(missing: list[str], results: Path) -> None:
    if missing:
        print(f"gen_results: {len(missing)} product(s) missing under {results}: {', '.join(missing)}", file=sys.stderr)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__.strip(), file=sys.stderr)
        sys.exit(2)
    res = results_dir()
    _report(generate(_dir_writer(Path(sys.argv[1])), res), res)
elif __name__ == "<run_path>":  # run by mkdocs-gen-files (runpy.run_path) during a build
    res = results_dir()
    _report(generate(_gen_files_writer(), res), res)
