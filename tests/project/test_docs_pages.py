"""The generated docs pages (docs/gen_results.py): the performance page reads the measurement
files and judges each line against its target; a missing file is named with its command."""

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("gen_results", ROOT / "docs" / "gen_results.py")
gen = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(gen)

BENCH = """# machine: 2 core(s) available
machine_reference_s 0.3 s
machine_reference_cpu_s 0.2 s
three_body_closed_form_per_point_us 0.61 us
ehd_per_collision_s 0.06 s
regime_map_1000x1000_s 0.42 s
speedup_closed_form_vs_best_peer nan x
not a figure line
machine_reference_at_end_s 0.3 s
"""


def test_bench_lines_split_figures_from_notes():
    figures, notes = gen.bench_lines(BENCH)
    assert figures == [
        ("machine_reference_s", "0.3", "s"),
        ("machine_reference_cpu_s", "0.2", "s"),
        ("three_body_closed_form_per_point_us", "0.61", "us"),
        ("ehd_per_collision_s", "0.06", "s"),
        ("regime_map_1000x1000_s", "0.42", "s"),
        ("speedup_closed_form_vs_best_peer", "nan", "x"),
        ("machine_reference_at_end_s", "0.3", "s"),
    ]
    assert notes == ["machine: 2 core(s) available", "not a figure line"]


def test_targets_are_judged_by_their_direction_and_nan_is_undecided():
    assert gen._target_cell("regime_map_1000x1000_s", "0.28", "s") == "<= 0.3: met"
    assert gen._target_cell("three_body_closed_form_per_point_us", "0.31", "us") == "<= 0.3: missed"
    assert gen._target_cell("speedup_closed_form_vs_best_peer", "31", "x") == ">= 30: met"
    assert gen._target_cell("speedup_closed_form_vs_best_peer", "29.9", "x") == ">= 30: missed"
    assert gen._target_cell("speedup_closed_form_vs_best_peer", "nan", "x") == ">= 30: undecided (not measured)"
    assert gen._target_cell("regime_map_workers", "2", "threads") == ""


def test_times_are_judged_on_the_reference_machine():
    # twice as slow a machine: 0.5 s there is 0.25 s on the reference machine
    assert gen._target_cell("regime_map_1000x1000_s", "0.5", "s", 0.3) == "<= 0.3: met (0.25 on the reference machine)"
    assert gen._target_cell("regime_map_1000x1000_s", "0.7", "s", 0.3).startswith("<= 0.3: missed")
    # a rate the other way: 8e5 lanes/s on the twice-as-slow machine is 1.6e6 on the reference machine
    assert (
        gen._target_cell("chain_n5_lanes_per_s", "8e5", "1/s", 0.3)
        == ">= 1e+06: met (1.6e+06 on the reference machine)"
    )
    assert gen._target_cell("chain_n5_lanes_per_s", "8e5", "1/s", 0.15) == ">= 1e+06: missed"
    # ratios are not scaled, and a time without the machine's figure cannot be judged
    assert gen._target_cell("speedup_closed_form_vs_best_peer", "31", "x", 0.3) == ">= 30: met"
    assert "undecided" in gen._target_cell("regime_map_1000x1000_s", "0.1", "s", float("nan"))
    assert (
        gen.machine_reference([("machine_reference_s", "0.2", "s"), ("machine_reference_at_end_s", "0.4", "s")])
        == 0.30000000000000004
    )
    assert gen._multiple("0.6", "us", 0.3) == "2e-06"
    assert gen._multiple("0.6", "s", 0.3) == "2"
    assert gen._multiple("31", "x", 0.3) == ""


def test_performance_page_shows_each_file_or_how_to_make_it(tmp_path):
    (tmp_path / "bench.txt").write_text(BENCH)
    page, missing = gen.performance_page(tmp_path)
    assert missing == ["default_run.txt"]
    assert "| `regime_map_1000x1000_s` | 0.42 | s | 1.4 | <= 0.3: met (0.21 on the reference machine) |" in page
    # a CPU time is scaled by the CPU figure of the same runs
    assert "| `ehd_per_collision_s` | 0.06 | s | 0.3 | <= 0.04: met (0.045 on the reference machine) |" not in page
    assert "| `ehd_per_collision_s` | 0.06 | s | 0.3 | <= 0.04: missed (0.045 on the reference machine) |" in page
    assert "* machine: 2 core(s) available" in page
    assert "tools/time_default_run.py --output results/default_run.txt" in page
