"""The generated docs pages (docs/gen_results.py): the performance page reads the measurement
files and judges each line against its target; a missing file is named with its command."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("gen_results", ROOT / "docs" / "gen_results.py")
gen = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gen)

BENCH = """# machine: 2 core(s) available
three_body_closed_form_per_point_us 0.61 us
regime_map_1000x1000_s 0.42 s
speedup_closed_form_vs_compiled_ode nan x
not a figure line
"""


def test_bench_lines_split_figures_from_notes():
    figures, notes = gen.bench_lines(BENCH)
    assert figures == [("three_body_closed_form_per_point_us", "0.61", "us"), ("regime_map_1000x1000_s", "0.42", "s"),
                       ("speedup_closed_form_vs_compiled_ode", "nan", "x")]
    assert notes == ["machine: 2 core(s) available", "not a figure line"]


def test_targets_are_judged_by_their_direction_and_nan_is_undecided():
    assert gen._target_cell("regime_map_1000x1000_s", "0.42") == "<= 0.5: met"
    assert gen._target_cell("three_body_closed_form_per_point_us", "0.61") == "<= 0.5: missed"
    assert gen._target_cell("speedup_closed_form_vs_compiled_ode", "31") == ">= 30: met"
    assert gen._target_cell("speedup_closed_form_vs_compiled_ode", "29.9") == ">= 30: missed"
    assert gen._target_cell("speedup_closed_form_vs_compiled_ode", "nan") == ">= 30: undecided (not measured)"
    assert gen._target_cell("regime_map_workers", "2") == ""


def test_performance_page_shows_each_file_or_how_to_make_it(tmp_path):
    (tmp_path / "bench.txt").write_text(BENCH)
    page, missing = gen.performance_page(tmp_path)
    assert missing == ["default_run.txt"]
    assert "| `regime_map_1000x1000_s` | 0.42 | s | <= 0.5: met |" in page
    assert "* machine: 2 core(s) available" in page
    assert "tools/time_default_run.py --output results/default_run.txt" in page
