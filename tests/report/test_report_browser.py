"""The Snakemake HTML report of a real run, opened in a real browser (headless Chromium).

Runs the small CI study (``.test/config/config.yaml``) in a copy of the workflow, builds
``snakemake --report``, opens it in Debian's Chromium through Playwright and clicks through
every category: every figure the run drew must be in the report and render (a decoded PNG
with a natural size and a screenshot that is not blank), every table must be shown as an
HTML table with the rows of its CSV source, and the landing page must name the studies.

Needs /usr/bin/chromium (Debian package ``chromium``) and the ``playwright`` package; without
them the test is skipped, unless CRADLE_REQUIRE_BROWSER=1 (CI), where it fails.
"""

import csv
import io
import os
import shutil
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.slow

REPO = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
# As the workplace's probe starts it: no sandbox as root, and no background connections
# (the machine has no network beyond the package registries).
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]

#: Every figure a default run of the CI study draws (results/**.png), by path.
FIGURES = {
    *(f"results/figures/fig{n:02d}.png" for n in range(5, 13)),
    "results/figures/work_precision.png",
    "results/uncertainty/table2.png",
    "results/simultaneous/simultaneous_ew.png",
    "results/simultaneous/work_precision.png",
    "results/figures/calibration.png",
}
#: Every table and text report, as its HTML page -> its source (CSV: rows are compared).
TABLES = {
    "results/report/table2.html": "results/table2.csv",
    "results/report/table2_extended.html": "results/table2_extended.csv",
    "results/report/table2_simultaneous.html": "results/simultaneous/table2_simultaneous.csv",
    "results/report/simultaneous_work_precision.html": "results/simultaneous/work_precision.csv",
    "results/report/uncertainty_table2.html": "results/uncertainty/table2_table2.md",
    "results/report/simultaneous_claim12.html": "results/simultaneous/claim12.md",
    "results/report/reproduction.html": "results/reproduction.md",
    "results/report/calibration.html": "results/calibration.md",
}


def _browser_or_skip():
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        sync_playwright = None
    missing = [
        what
        for what, ok in (("playwright", sync_playwright is not None), (CHROMIUM, Path(CHROMIUM).is_file()))
        if not ok
    ]
    if missing:
        if os.environ.get("CRADLE_REQUIRE_BROWSER") == "1":
            pytest.fail(f"browser test required but missing: {', '.join(missing)}")
        pytest.skip(f"no browser: missing {', '.join(missing)}")
    return sync_playwright


def _snakemake(root: Path, *args: str, timeout: float = 1500) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", *args], cwd=root, capture_output=True, text=True, timeout=timeout
    )
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-4000:]


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    sync_playwright = _browser_or_skip()
    root = tmp_path_factory.mktemp("report") / "w"
    root.mkdir()
    shutil.copy2(REPO / "Snakefile", root / "Snakefile")
    for d in ("workflow", "profiles", "config"):
        shutil.copytree(REPO / d, root / d, ignore=shutil.ignore_patterns("__pycache__"))
    shutil.copytree(REPO / ".test" / "config", root / ".test" / "config")
    _snakemake(root, "-c2", "--directory", ".test")
    _snakemake(root, "--directory", ".test", "--report", "report.html", timeout=300)
    return sync_playwright, root / ".test"


def _open(sync_playwright, path: Path):
    pw = sync_playwright().start()
    browser = pw.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
    page = browser.new_page(viewport={"width": 1400, "height": 1000})
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.goto(path.as_uri())
    page.wait_for_function("typeof results === 'object' && Object.keys(results).length > 0")
    return pw, browser, page, errors


def _not_blank(png_bytes: bytes) -> int:
    """The number of distinct colours in a screenshot (a blank area has one or two)."""
    from PIL import Image

    with Image.open(io.BytesIO(png_bytes)) as im:
        colours = im.convert("RGB").getcolors(maxcolors=1 << 20)
    return len(colours) if colours is not None else 1 << 20


SHOWN = """() => {
    const img = Array.from(document.images).find(i => i.src.startsWith('data:image/png'));
    const frame = document.querySelector('iframe');
    const name = el => el.getAttribute('src').match(/filename=([^;,]+)/)[1];
    if (img && img.complete && img.naturalWidth > 0) return ['img', name(img)];
    if (frame) return ['html', name(frame)];
    return null;
}"""


def test_every_figure_and_table_of_the_run_renders(report):
    sync_playwright, workdir = report
    drawn = {p.relative_to(workdir).as_posix() for p in (workdir / "results").rglob("*.png")}
    assert drawn == FIGURES, "the CI study draws other figures than this test expects"
    pw, browser, page, errors = _open(sync_playwright, workdir / "report.html")
    try:
        items = page.evaluate("Object.fromEntries(Object.entries(results).map(([p, r]) => [p, r.labels]))")
        assert FIGURES <= set(items), f"figures not in the report: {sorted(FIGURES - set(items))}"
        assert set(TABLES) <= set(items), f"tables not in the report: {sorted(set(TABLES) - set(items))}"
        assert all(lab and lab.get("name") for lab in items.values()), "every report item needs a name label"
        by_label = {}
        for path, lab in items.items():
            by_label.setdefault(lab["name"], []).append(Path(path).name)
        viewed = []  # (kind, file name, rows of the shown table)
        for category in page.evaluate("Object.keys(categories)"):
            page.locator("nav span", has_text=category).first.click()
            rows = page.locator("nav tr:has(a[iconname=eye])")
            assert rows.count() > 0, f"category {category!r} lists no item"
            for i in range(rows.count()):
                label = rows.nth(i).locator("td").first.inner_text().strip()
                expected = by_label[label]
                rows.nth(i).locator("a[iconname=eye]").click()
                page.wait_for_function(f"() => {{ const s = ({SHOWN})(); return s && {expected!r}.includes(s[1]); }}")
                kind, filename = page.evaluate(f"({SHOWN})()")
                if kind == "img":
                    img = page.locator("img[src^='data:image/png']").first
                    width, height = img.evaluate("i => [i.naturalWidth, i.naturalHeight]")
                    assert width > 100 and height > 100, (filename, width, height)
                    assert _not_blank(img.screenshot()) > 16, f"{filename} renders blank"
                    viewed.append(("img", filename, None))
                else:
                    frame = next(f for f in page.frames if f.url.startswith("data:text/html"))
                    frame.wait_for_load_state()
                    assert frame.evaluate("document.body.innerText.trim().length") > 0, filename
                    viewed.append(
                        (
                            "html",
                            filename,
                            (
                                frame.evaluate("document.querySelectorAll('table tr').length"),
                                frame.evaluate("document.body.innerText"),
                            ),
                        )
                    )
            page.locator("nav").get_by_text("Results", exact=True).first.click()
        assert Counter(f for k, f, _ in viewed if k == "img") == Counter(Path(f).name for f in FIGURES)
        tables = {f: n for k, f, n in viewed if k == "html"}
        for html, source in TABLES.items():
            name = Path(html).name
            assert name in tables, f"{name} was not shown"
            if source.endswith(".csv"):
                with open(workdir / source, newline="", encoding="utf-8") as fh:
                    n_rows = sum(1 for _ in csv.reader(fh))  # header and data rows
                assert tables[name][0] == n_rows, (name, tables[name][0], n_rows)
            else:  # Markdown: its first heading is the page's first text, its table rows are rows
                md = (workdir / source).read_text(encoding="utf-8")
                heading = next(line.lstrip("#").strip() for line in md.splitlines() if line.startswith("#"))
                assert tables[name][1].lstrip().startswith(heading), (name, heading)
                md_rows = sum(1 for line in md.splitlines() if line.startswith("|") and not set(line) <= set("|-: "))
                assert tables[name][0] == md_rows, (name, tables[name][0], md_rows)
        assert not errors, errors
    finally:
        browser.close()
        pw.stop()


def test_landing_page_names_every_study(report):
    sync_playwright, workdir = report
    config = yaml.safe_load((workdir / "config" / "config.yaml").read_text(encoding="utf-8"))
    pw, browser, page, errors = _open(sync_playwright, workdir / "report.html")
    try:
        text = page.inner_text("body")
        assert "Stokes' cradle" in text
        for name, study in config["studies"].items():
            assert name in text and study["description"] in text, name
        assert not errors, errors
    finally:
        browser.close()
        pw.stop()
