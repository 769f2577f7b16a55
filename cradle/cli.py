"""The ``cradle`` command line (also ``python -m cradle``).

    cradle cases
    cradle collide --case NAME --velocity V [V ...] [--p-gt PA] [--model M] [--solver S] [--json]
    cradle critical --case NAME [--model M] [--p-gt PA]
    cradle bench

Bad input exits with status 2 and one line naming the input and what is allowed;
``critical`` exits with status 1 when a critical St is undecided (outside the searched range).
On a terminal, the progress of long loops (done/total, rate, time left; :mod:`cradle.progress`)
and the ``cradle`` loggers' other messages go to stderr; piped, only warnings do.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import re
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from cradle._version import __version__
from cradle.analysis.chains import chain_critical_stokes
from cradle.analysis.transitions import critical_stokes, searched_note
from cradle.bench import main as bench_main
from cradle.config import TOP_LEVEL_KEYS
from cradle.config.study import check_limits, load_raw_library
from cradle.config.uncertainty import study_from_config
from cradle.errors import CradleInputError
from cradle.io.datasets import write_dataset, write_text
from cradle.io.library import DEFAULT_DATA_DIR, build_library, load_library
from cradle.io.uncertainty import uncertainty_dataset
from cradle.io.yaml_strict import load_yaml_strict
from cradle.physics.constants import P_GT_DEFAULT
from cradle.physics.inputs import speeds
from cradle.physics.models import MODELS, get_model
from cradle.physics.parameters import OUTCOME_NAMES, TWO_BODY_OUTCOMES, check_p_gt
from cradle.plot.uncertainty import plot_robust_bands
from cradle.progress import Progress, chunks
from cradle.report.chains import chain_rows, chain_summary
from cradle.report.uncertainty import claim_11_summary, table2_robustness_markdown
from cradle.solvers.base import CRITERION_NAMES, STATUS_NAMES
from cradle.solvers.collide import collide
from cradle.solvers.registry import SOLVERS, check_solver, get_solver
from cradle.solvers.series import velocity_for_stokes

logger = logging.getLogger("cradle.cli")


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None


#: Every spelling of a negative number (argparse's own reads "-1e-300" as an option and refuses it
#: before the value's check could name the option and the allowed range).
_NEGATIVE_NUMBER = re.compile(r"^-(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?$|^-(?:inf|infinity|nan)$", re.IGNORECASE)


def _numbers_as_values(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    parser._negative_number_matcher = _NEGATIVE_NUMBER
    return parser


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="cradle",
        description="Wetted-particle collisions (Donahue et al. 2010).",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    p.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    p.add_argument("--config-dir", default=None, help="directory with materials.yaml, oils.yaml, cases.yaml")
    sub = p.add_subparsers(dest="command", required=True)

    sub.add_parser("cases", help="list the cases with their key parameters")
    sub.add_parser(
        "uncertainty", help="one uncertainty study (cradle uncertainty --help for its options)", add_help=False
    )

    c = _numbers_as_values(
        sub.add_parser(
            "collide",
            help="collide a case at one or more impact velocities",
            formatter_class=argparse.ArgumentDefaultsHelpFormatter,
        )
    )
    c.add_argument("--case", required=True)
    c.add_argument("--velocity", required=True, nargs="+", type=_float, metavar="V", help="striker speed, m/s")
    c.add_argument("--p-gt", type=_float, default=P_GT_DEFAULT, help="glass-transition pressure, Pa (absolute)")
    c.add_argument("--model", default="current", help=f"one of {', '.join(MODELS)}")
    c.add_argument("--solver", default=None, help="closed_form (default), ode, or ehd (kd2006)")
    for name, entry in SOLVERS.items():  # the solvers whose integrator the command line tunes
        if entry.cli_defaults:
            d = dict(entry.cli_defaults)
            c.add_argument(
                "--method",
                default=None,
                help=f"solve_ivp method for --solver {name}: "
                f"{', '.join(entry.accepted_methods)} (default {d['method']})",
            )
            c.add_argument(
                "--rtol",
                type=_float,
                default=None,
                help=f"relative tolerance for --solver {name} (default {d['rtol']:g})",
            )
    c.add_argument("--json", action="store_true", help="print a JSON list, one object per velocity")

    k = _numbers_as_values(
        sub.add_parser(
            "critical",
            help="critical Stokes numbers of a three-body case",
            formatter_class=argparse.ArgumentDefaultsHelpFormatter,
        )
    )
    k.add_argument("--case", required=True)
    k.add_argument("--model", default="current")
    k.add_argument("--p-gt", type=_float, default=P_GT_DEFAULT)

    b = sub.add_parser(
        "bench",
        help="run the speed/accuracy benchmarks, one line per figure",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter,
    )
    b.add_argument("--quick", action="store_true", help="smaller problem sizes (for smoke tests)")
    return p


def _cases(lib) -> None:
    print(
        f"{'case':<11} {'kind':<10} {'material':<20} {'oil':<17} {'mu/cP':>7} {'x0_12/um':>9} "
        f"{'x0_23/um':>9} {'x_exc/um':>9} {'v range/(m/s)':>14}  experimental"
    )
    for name, c in lib.cases.items():
        if c.kind == "chain":
            continue
        if c.kind == "three_body":
            vr = f"{c.velocity_range[0]:g}-{c.velocity_range[1]:g}"
            print(
                f"{name:<11} {c.kind:<10} {c.material.name:<20} {c.oil.name:<17} {c.viscosity_cP:>7g} "
                f"{c.x0_12 * 1e6:>9g} {c.x0_23 * 1e6:>9g} {c.x_excess_23 * 1e6:>9.6g} {vr:>14}  "
                f"{','.join(c.experimental_outcomes)}"
            )
        else:
            print(
                f"{name:<11} {c.kind:<10} {c.material.name:<20} {c.oil.name:<17} {c.viscosity_cP:>7g} "
                f"{c.x0 * 1e6:>9g} {'-':>9} {'-':>9} {'-':>14}"
            )
    chains = [n for n, c in lib.cases.items() if c.kind == "chain"]
    if chains:
        print(f"\n{'chain case':<24} {'bodies':<12} contacts (x0/um, bridge x_excess/um, e_d)")
        for name in chains:
            print(f"{name:<24} {chain_summary(lib.cases[name])}")


def json_row(row: dict) -> dict:
    """``row`` with every non-finite number as null (JSON has no NaN or infinity); the fields so
    replaced are listed in ``nonfinite`` and an ``ok`` status becomes ``nonfinite``."""
    out, bad = {}, {}
    for k, value in row.items():
        if isinstance(value, float) and not math.isfinite(value):
            bad[k] = "nan" if math.isnan(value) else ("inf" if value > 0 else "-inf")
            value = None
        out[k] = value
    if bad:
        out["nonfinite"] = bad
        if out.get("status") == "ok":
            out["status"] = "nonfinite"
    return out


def _num(x) -> float | None:
    x = float(x)
    return None if math.isnan(x) else x


def _status(name: str, marginal, i: int) -> str:
    """The solver status, or 'marginal' for an ok time-integrator decision near the boundary."""
    return "marginal" if name == "ok" and marginal is not None and bool(marginal[i]) else name


def _option(key: str, fn, *a):
    """Call ``fn``; re-key its input error to the command-line option that carried the value."""
    try:
        return fn(*a)
    except CradleInputError as exc:
        raise CradleInputError(key, str(exc).split(": ", 1)[-1]) from None


def _collide(lib, args) -> int:

    case = _option("--case", lib.case, args.case)
    model = _option("--model", get_model, args.model)
    solver = _option("--solver", check_solver, model, args.solver)
    v = _option("--velocity", speeds, "velocities", args.velocity)
    p_gt = check_p_gt(args.p_gt, "--p-gt")
    entry = get_solver(solver)
    defaults = dict(entry.cli_defaults)
    if not defaults:
        tunable = " or ".join(n for n, e in SOLVERS.items() if e.cli_defaults)
        for opt, value in (("--method", args.method), ("--rtol", args.rtol)):
            if value is not None:
                raise CradleInputError(opt, f"applies to --solver {tunable} only; this run uses solver {solver!r}")
    options = None
    if defaults:
        methods = entry.accepted_methods
        if args.method is not None and args.method not in methods:
            raise CradleInputError("--method", f"unknown method {args.method!r}; allowed: {', '.join(methods)}")
        options = _option(
            "--rtol",
            lambda method, rtol: entry.options_type(method=method, rtol=rtol),
            args.method or defaults["method"],
            defaults["rtol"] if args.rtol is None else args.rtol,
        )
    rows = []
    with Progress(f"collide {case.name} {model.name} ({solver})", v.size, "speeds") as progress:
        for sl in chunks(v.size, progress):  # speeds are independent: each chunk reported as it ends
            rows += _collide_rows(case, model, solver, v[sl], p_gt, options)
    if args.json:
        print(json.dumps([json_row(r) for r in rows], indent=1, allow_nan=False))
        return 0
    for r in rows:
        if case.kind == "chain":
            print(
                f"v0={r['velocity']:<8g} {r['partition']:<10} "
                + " ".join(f"{c}: St={st:.5g} e_w={e:.5f}" for c, st, e in zip(r["contact"], r["stokes"], r["e_w"]))
                + f" collisions={r['n_collisions']}{' CAPPED' if r['capped'] else ''}"
                + f"{'' if r['status'] == 'ok' else ' status=' + r['status']}{'' if r['valid'] else ' INVALID'}"
                + _outside_validity_text(r)
            )
        elif case.kind == "three_body":
            print(
                f"v0={r['velocity']:<8g} St={r['stokes']:<9.5g} e_w12={r['e_w12']:<9.5f} e_w23={r['e_w23']:<9.5f} "
                f"{r['outcome']:<4}{' collisions=' + str(r['n_collisions']) if 'n_collisions' in r else ''}"
                f"{' CAPPED' if r['capped'] else ''}"
                f"{'' if r['status'] == 'ok' else ' status=' + r['status']}"
            )
        else:
            print(
                f"v0={r['velocity']:<8g} St={r['stokes']:<9.5g} e_w={r['e_w']:<9.5f} "
                f"{'agglomerated' if r['outcome'] == 'agglomerate' else 'rebound' + ('' if r.get('criterion', 'none') == 'none' else ' (' + r['criterion'] + ')')}"
                f"{'' if r['status'] == 'ok' else ' status=' + r['status']}"
            )
    return 0


def _outside_validity_text(row: dict) -> str:
    """' OUTSIDE VALIDITY (1-2: reynolds)' for a chain row with contacts outside the models' validity."""
    bad = [f"{c}: {names}" for c, names in zip(row["contact"], row.get("outside_validity", ())) if names]
    return f" OUTSIDE VALIDITY ({'; '.join(bad)})" if bad else ""


#: The API argument behind each ``cradle collide`` option.
_COLLIDE_OPTIONS = {
    "velocities": "--velocity",
    "p_gt": "--p-gt",
    "model": "--model",
    "solver": "--solver",
    "options": "--method",
    "method": "--method",
    "rtol": "--rtol",
}


def _collide_rows(case, model, solver, v, p_gt, options) -> list[dict]:
    """One row per speed of ``v`` (the output of ``cradle collide``)."""
    try:
        res = collide(case, model, v, p_gt=p_gt, solver=solver, options=options)
    except CradleInputError as exc:
        option = _COLLIDE_OPTIONS.get(exc.key.split("[")[0], exc.key)
        raise CradleInputError(option, str(exc).split(": ", 1)[-1]) from None
    rows = []
    if case.kind == "chain":
        return chain_rows(case, res, p_gt)
    if case.kind == "three_body":
        for i in range(v.size):
            rows.append(
                dict(
                    case=case.name,
                    model=model.name,
                    solver=solver,
                    velocity=float(v[i]),
                    p_gt=p_gt,
                    stokes=float(res.stokes[i]),
                    outcome=OUTCOME_NAMES[res.outcome[i]],
                    e_w12=float(res.e_w12[i]),
                    e_w23=float(res.e_w23[i]),
                    n_collisions=int(res.n_collisions[i]),
                    capped=bool(res.capped[i]),
                    first_criterion_12=CRITERION_NAMES[res.first_criterion_12[i]],
                    first_criterion_23=CRITERION_NAMES[res.first_criterion_23[i]],
                    status=_status(STATUS_NAMES[res.solver_status[i]], res.marginal, i),
                )
            )
    else:
        for i in range(v.size):
            rows.append(
                dict(
                    case=case.name,
                    model=model.name,
                    solver=solver,
                    velocity=float(v[i]),
                    p_gt=p_gt,
                    stokes=float(res.stokes[i]),
                    outcome=TWO_BODY_OUTCOMES[0 if res.agglomerated[i] else 1],
                    e_w=float(res.e_w[i]),
                    n_collisions=1,
                    criterion=CRITERION_NAMES[res.criterion[i]],
                    rebound_gap_um=_num(res.rebound_gap[i] * 1e6),
                    status=_status(STATUS_NAMES[res.status[i]], res.diagnostics.get("marginal"), i),
                    nfev=int(res.nfev[i]),
                )
            )
    return [_keys_that_apply(model, res, r, i) for i, r in enumerate(rows)]


#: per-collision diagnostics of the film models that converge under grid refinement (printed)
CONVERGED_DIAGNOSTICS = (
    "peak_force_N",
    "mean_contact_pressure_Pa",
    "central_gap_m",
    "frozen_radius_m",
    "log10_viscosity_rise",
)


def _keys_that_apply(model, res, row: dict, i: int) -> dict:
    """A model without rebound criteria (the film models: the rebound is elastic) has no p_gt, no
    criterion and, three-body, no sequence of collisions to count: those keys are dropped. Its
    solver message and its converged diagnostics are added."""
    if model.glass_transition or model.roughness or model.xr_mode != "none":
        return row
    for key in ("p_gt", "criterion", "first_criterion_12", "first_criterion_23"):
        row.pop(key, None)
    if "e_w12" in row:
        row.pop("n_collisions", None)
    if getattr(res, "messages", None):
        row["message"] = res.messages[i]
    diagnostics = getattr(res, "diagnostics", None) or {}
    for key in CONVERGED_DIAGNOSTICS:
        if key in diagnostics:
            row[key] = _num(diagnostics[key][i]) if math.isfinite(float(diagnostics[key][i])) else None
    return row


def _critical(lib, args) -> int:

    case = _option("--case", lib.case, args.case)
    if case.kind == "chain":
        return _critical_chain(case, _option("--model", get_model, args.model), check_p_gt(args.p_gt, "--p-gt"))
    if case.kind != "three_body":
        raise CradleInputError("--case", f"{case.name!r} is a two-body case; critical works on three-body cases")
    model = _option("--model", get_model, args.model)
    # the simultaneous model is a time integration per point: a coarser grid and tolerance
    kw = dict(get_solver(model.solver).critical_search)
    res = critical_stokes(case, model, check_p_gt(args.p_gt, "--p-gt"), **kw)
    undecided = False
    for pair in ("12", "23"):
        st = res[f"st_c{pair}"]
        if math.isnan(st):
            undecided = True
            print(searched_note(res, pair) + ": undecided")
            continue
        print(f"St_c,{pair[0]}-{pair[1]} = {st:.10g}  (v0 = {float(velocity_for_stokes(case, st)):.6g} m/s)")
    return 1 if undecided else 0


def _critical_chain(case, model, p_gt) -> int:
    res = chain_critical_stokes(case, model, p_gt, **dict(get_solver(model.solver).critical_search))
    undecided = False
    for c, st, st_ref, v, where in zip(
        res["contact"], res["st_c"], res["st_c_reference"], res["velocity_c"], res["searched"]
    ):
        if math.isnan(st):
            undecided = True
            print(f"St_c,{c}: undecided ({where} the searched range of the St axis {res['st_limits']})")
            continue
        print(f"St_c,{c} = {st:.10g}  (v0 = {v:.6g} m/s; St of contact {res['reference_contact']} = {st_ref:.10g})")
    return 1 if undecided else 0


#: The sections of a workflow config that ``cradle uncertainty --config`` reads.
UNCERTAINTY_READS = (
    "data_dir",
    "materials_file",
    "oils_file",
    "cases_file",
    "materials",
    "oils",
    "cases",
    "limits",
    "uncertainty",
)


def uncertainty_inputs(config: str | None, study_name: str, config_dir: str | None = None):
    """What ``cradle uncertainty`` runs: (study, its config entry, the raw library) from a workflow
    config file (its library, limits and ``uncertainty.<study_name>``), read as the workflow reads it."""
    cfg: dict = {}
    if config:
        cfg = load_yaml_strict(config, "--config")
        unknown = [k for k in cfg if k not in TOP_LEVEL_KEYS]
        if unknown:
            raise CradleInputError(
                str(unknown[0]),
                f"unknown top-level key of {config} (a misspelled section?); allowed: {', '.join(TOP_LEVEL_KEYS)}",
            )
        ignored = [k for k in cfg if k not in UNCERTAINTY_READS]
        if ignored:
            logger.warning(
                "cradle uncertainty reads only %s of %s; ignored: %s",
                ", ".join(k for k in UNCERTAINTY_READS if k in cfg),
                config,
                ", ".join(ignored),
            )
    if config_dir is not None:
        if any(k in cfg for k in ("data_dir", "materials_file", "oils_file", "cases_file")):
            raise CradleInputError(
                "--config-dir", f"{config} names its own data files (data_dir or *_file); give one or the other"
            )
        cfg["data_dir"] = str(config_dir)
    elif not any(k in cfg for k in ("data_dir", "materials_file", "oils_file", "cases_file")):
        cfg["data_dir"] = str(DEFAULT_DATA_DIR)  # the package's data files, as cradle.load_library() reads
    try:
        raw = load_raw_library(cfg)
    except CradleInputError as exc:
        if config_dir is None or exc.key != "data_dir":
            raise
        raise CradleInputError("--config-dir", str(exc).split(": ", 1)[-1]) from None
    library = build_library(raw["materials"], raw["oils"], raw["cases"])
    studies = cfg.get("uncertainty") or {}
    if config and not isinstance(studies, dict):
        raise CradleInputError("uncertainty", f"must map study names to study settings, got {studies!r}")
    if config:
        if study_name not in studies:
            raise CradleInputError(
                f"uncertainty.{study_name}", f"no such study; available: {', '.join(studies) or '(none)'}"
            )
        entry = studies[study_name]
    else:
        entry = {}
    study = study_from_config(study_name, entry, library, check_limits(cfg.get("limits")).max_lanes)
    return study, entry, raw


def _uncertainty(argv: Sequence[str] | None = None, config_dir: str | None = None) -> int:
    """``cradle uncertainty [--config config/config.yaml] [--study default] [--out DIR]``: one uncertainty study."""
    ap = argparse.ArgumentParser(
        prog="cradle uncertainty",
        description="robust and ambiguous outcome bands over "
        "uncertain inputs; --config reads a workflow config's library (data_dir, *_file "
        "and inline materials, oils, cases), limits and uncertainty section",
    )
    ap.add_argument("--config", default=None, help="a workflow config YAML with an 'uncertainty' mapping of studies")
    ap.add_argument("--study", default="default", help="study name in the config (default: %(default)s)")
    ap.add_argument("--out", default="results/uncertainty", help="output directory (default: %(default)s)")
    args = ap.parse_args(argv)
    study, entry, raw = uncertainty_inputs(args.config, args.study, config_dir)
    t0 = time.perf_counter()
    ds = uncertainty_dataset(study, progress=print)
    out = Path(args.out)
    write_dataset(ds, out / f"{study.name}.nc", spec={"uncertainty": {args.study: entry}}, library=raw)
    plot_robust_bands(ds).savefig(out / f"{study.name}.png", dpi=150)

    write_text(table2_robustness_markdown(ds), out / f"{study.name}_table2.md")
    print(claim_11_summary(ds)["text"] if "x0_23_bound_sequence" in ds else "")
    print(f"total {time.perf_counter() - t0:.1f} s")
    return 0


def terminal_logging(stream=None) -> logging.Handler | None:
    """Show the ``cradle`` loggers' INFO lines (progress included) on ``stream`` (stderr) when it is a
    terminal; returns the handler added (None: not a terminal, or a handler is there already)."""
    stream = sys.stderr if stream is None else stream
    root = logging.getLogger("cradle")
    if not (hasattr(stream, "isatty") and stream.isatty()) or root.handlers:
        return None
    handler = logging.StreamHandler(stream)
    handler.setFormatter(logging.Formatter("cradle: %(message)s"))
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    return handler


#: Exit statuses: bad input (an error naming the option), an undecided critical St, a failed
#: write of the output (sysexits' EX_IOERR), a reader that closed the pipe (128 + SIGPIPE, as a
#: Unix filter killed by SIGPIPE reports).
EXIT_BAD_INPUT, EXIT_UNDECIDED, EXIT_IO_ERROR, EXIT_BROKEN_PIPE = 2, 1, 74, 141

#: API argument names and the command-line option that carries them.
_GLOBAL_OPTIONS = {"config_dir": "--config-dir"}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    level = logging.getLogger("cradle").level
    handler = terminal_logging()
    try:
        status = _main(argv)
        if sys.stdout is not None:
            sys.stdout.flush()  # a full disk or a closed pipe shows here, not at interpreter exit
        return status
    except BrokenPipeError:
        _silence_stdout()
        return EXIT_BROKEN_PIPE
    except OSError as exc:
        if exc.filename is None:  # writing stdout failed (a file the command wrote names itself)
            _silence_stdout()
            print(f"cradle: error: cannot write the output: {exc.strerror or exc}", file=sys.stderr)
            return EXIT_IO_ERROR
        print(f"cradle: error: {exc.filename}: {exc.strerror or exc}", file=sys.stderr)
        return EXIT_IO_ERROR
    finally:
        if handler is not None:
            logging.getLogger("cradle").removeHandler(handler)
            logging.getLogger("cradle").setLevel(level)


def _silence_stdout() -> None:
    """Point stdout at /dev/null, so that the interpreter's last flush of unwritten output fails
    no more (the recipe of Python's signal documentation for SIGPIPE)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, AttributeError, ValueError):
        pass


def _main(argv: list[str]) -> int:
    parser = _parser()
    args, rest = parser.parse_known_args(argv)
    if args.command != "uncertainty" and rest:
        parser.error(f"unrecognized arguments: {' '.join(rest)}")
    try:
        if args.command == "uncertainty":
            return _uncertainty(rest, config_dir=args.config_dir)
        lib = _option_of(load_library, args.config_dir)
        if args.command == "cases":
            _cases(lib)
            return 0
        if args.command == "collide":
            return _collide(lib, args)
        if args.command == "critical":
            return _critical(lib, args)
        if args.command == "bench":
            return bench_main(quick=args.quick)
    except CradleInputError as exc:
        print(f"cradle: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    raise AssertionError(f"unhandled command {args.command!r}")  # argparse allows only the commands above


def _option_of(fn, *a):
    """Call ``fn``; an input error keyed by an argument name is re-keyed to its command-line option."""
    try:
        return fn(*a)
    except CradleInputError as exc:
        if exc.key in _GLOBAL_OPTIONS:
            raise CradleInputError(_GLOBAL_OPTIONS[exc.key], str(exc).split(": ", 1)[-1]) from None
        raise


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
