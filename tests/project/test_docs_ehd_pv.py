"""docs/gen_results.py: the ehd-pv grid study of results/piezoviscous.nc on the EHD results page."""

import math

import xarray as xr
from test_docs_results import _gen_results


def test_ehd_page_shows_the_ehd_pv_grid_study_and_names_the_peak_a_grid_diagnostic(tmp_path):
    """docs/gen_results.py: the ehd-pv estimate of results/piezoviscous.nc goes under the ehd-pv
    heading (not kd2006's), with its film measures, the axis peak named a grid diagnostic."""
    est = {
        "case": "tb_hmu_ss",
        "models": {
            "ehd-pv": {
                "grids": [24, 48, 96],
                "stokes": [3.0],
                "e_w": [[0.1079], [0.1073], [0.1072]],
                "e_w_order": [2.7],
                "e_w_error": [1.1e-4],
                "e_w_asymptotic": [True],
                "st_c": [2.3867, 2.3903, 2.3916],
                "st_c_order": 1.41,
                "st_c_error": 2.2e-3,
                "st_c_asymptotic": True,
                "st_c_rtol": 5e-4,
                "failed": 0,
                "st_c_failed": 0,
                "cpu_s": 10.0,
                "film_measures": {
                    "central_gap_m": {
                        "values": [[1.937e-5], [1.9446e-5], [1.9464e-5]],
                        "order": [2.0],
                        "error": [1.9e-8],
                        "asymptotic": [True],
                        "verdict": ["asymptotic"],
                    },
                    "grid_peak_pressure_Pa": {
                        "values": [[8.6e10], [1.7e11], [3.5e11]],
                        "order": [math.nan],
                        "error": [1.8e11],
                        "asymptotic": [False],
                        "verdict": ["not asymptotic"],
                    },
                },
            }
        },
    }
    from cradle.io.datasets import add_grid_error

    add_grid_error(xr.Dataset(attrs={"title": "t"}), [est]).to_netcdf(tmp_path / "piezoviscous.nc")
    pages = {}
    _gen_results().generate(lambda path, data: pages.__setitem__(path, data), tmp_path)
    page = pages["results/ehd.md"]
    kd, pv = page.split("## Model ehd-pv")
    assert "tb_hmu_ss" not in kd and "#### tb_hmu_ss, model ehd-pv" in pv
    assert "| largest nodal pressure (grid diagnostic, not a result) [Pa] | 3 |" in pv
    assert "| smallest central film thickness [m] | 3 | 1.937e-05 | 1.9446e-05 | 1.9464e-05 | 2 | asymptotic |" in pv


# ---------------------------------------------------------------- the ehd-pv results page

ROOT = __import__("pathlib").Path(__file__).resolve().parents[2]


def _rows():
    import sys

    sys.path.insert(0, str(ROOT / "tests" / "analysis"))
    from test_piezoviscous import _two_body_row
    from test_piezoviscous_order import _order_row

    rows = [_order_row("hmu_cs_tk"), _order_row("lmu_cs_tk")]
    rows[0]["grid_error"] = {
        "grids": [24, 48, 96],
        "st_c12": [2.8925, 2.9403, 2.953],
        "st_c23": [1.8677, 1.8799, 1.8832],
        "st_c12_order": 1.92,
        "st_c23_order": 1.87,
        "st_c12_error": 0.017,
        "st_c23_error": 0.0046,
        "st_c12_verdict": "asymptotic",
        "st_c23_verdict": "not asymptotic",
        "outcome_changes": [2.39],
        "flagged": 1,
        "cpu_s": 100.0,
    }
    two = _two_body_row("tb_hmu_ss")
    two["st_c"] = {"ehd-pv": 2.39, "kd2006": 2.261, "current": 3.0}
    return rows, [two]


def _page(rows, two_body):
    import json

    from cradle.report.piezoviscous_pages import summary, summary_json, summary_markdown

    return summary_markdown(json.loads(summary_json(summary(rows, two_body))))


def _cells(md, first):
    return [[c.strip() for c in x.strip().strip("|").split("|")] for x in md.splitlines() if x.startswith(f"| {first}")]


def test_results_page_is_written_from_the_rows_and_follows_them():
    """Every number on the page comes from the rows: St_c ± grid error of the default (middle)
    grid, the shift against alpha = 0, the two-body shift against kd2006, the sweep's and the
    order study's cells, claim 13; a change of a row's value changes the page."""
    rows, two = _rows()
    md = _page(rows, two)
    row = _cells(md, "hmu_cs_tk")[0]
    assert row[4] == "FA, NC, FS †"  # an in-range outcome changes on refinement
    assert row[5] == "2.94 ± 0.017" and row[6] == "1.88 ± 0.0046, not asymptotic"
    assert row[7] == "2 / 1.9" and row[8] == "+45.0 % / -1.1 %"  # 2.9 against 2.0, 1.88 against 1.9
    assert row[9] == "1"  # the grid study's flagged lane
    assert _cells(md, "tb_hmu_ss")[0][2:5] == ["2.261", "2.39", "+5.7 %"]
    assert "St_c,1-2 on 24 / 48 / 96 cells 2.893 / 2.94 / 2.953 (order 1.92)" in md
    assert ["hmu_cs_tk", "0", "sequential", "FA, NC", "> 100", "1", "St_c,2-3 < St_c,1-2", "0"] in _cells(
        md, "hmu_cs_tk"
    )
    assert "Ball 2 feeling both films at once does not set the order" in md
    assert "**Verdict: does not hold.**" in md  # no sequence equals FA, RNC, FS; St_c equal at both viscosities
    rows[0]["grid_error"]["st_c12"][1] = 3.1234
    rows[1]["ehd_pv"]["nominal"]["in_range"] = ("FA", "RNC", "FS")
    md2 = _page(rows, two)
    assert md2 != md and _cells(md2, "hmu_cs_tk")[0][5] == "3.123 ± 0.017"
    assert "**Verdict: partly.**" in md2


def test_docs_embed_the_page_of_the_committed_summary():
    """docs/ehd_pv.md embeds docs/generated/ehd_pv_results.md (pymdownx.snippets, a missing file
    fails the build), and that page is what the committed summary gives."""
    import json

    import yaml

    from cradle.report.piezoviscous_pages import DOCS_PAGE, DOCS_SUMMARY, summary_markdown

    page = (ROOT / "docs" / "ehd_pv.md").read_text(encoding="utf-8")
    assert f'--8<-- "{DOCS_PAGE}"' in page
    cfg = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8").replace("!!python", "#"))
    snippets = next(e for e in cfg["markdown_extensions"] if isinstance(e, dict) and "pymdownx.snippets" in e)
    assert snippets["pymdownx.snippets"]["check_paths"] is True
    s = json.loads((ROOT / DOCS_SUMMARY).read_text(encoding="utf-8"))
    assert (ROOT / DOCS_PAGE).read_text(encoding="utf-8") == summary_markdown(s)
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text(encoding="utf-8"))["piezoviscous"]
    cases = [c["case"] for c in s["cases"]]
    assert cases and set(cases) <= set(cfg["cases"])
    assert all(c["grid"] for c in s["cases"] if c["case"] in cfg["grid_error_cases"])


def test_every_number_typed_in_docs_ehd_pv_is_traceable():
    """No result is typed in docs/ehd_pv.md: every number in its text (outside the embedded page)
    is found in the generated page, the config, the data library or the sources of the model (an
    input, a constant, a setting of the physics, the EHD solvers or the config), never only in
    the docs."""
    import re

    text = (ROOT / "docs" / "ehd_pv.md").read_text(encoding="utf-8").replace("−", "-")
    sources = [(ROOT / "docs" / "generated" / "ehd_pv_results.md"), ROOT / "config" / "config.yaml"]
    for package in ("physics", "solvers/ehd", "config"):
        sources += sorted((ROOT / "cradle" / package).rglob("*.py"))
    sources += sorted((ROOT / "cradle" / "data").glob("*.yaml"))
    pool = "\n".join(p.read_text(encoding="utf-8") for p in sources)
    number = re.compile(r"(?<![\w.])\d+(?:[.,]\d+)*(?:e-?\d+)?")
    found = set(number.findall(pool))
    typed = [n for n in number.findall(text) if n not in found]
    assert typed == []
