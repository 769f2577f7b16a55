"""Snakemake script (rule report_tables): every CSV table and Markdown report as an HTML page.

The Snakemake report shows images, PDF and HTML inline and offers anything else only as a
download, so every table and text report of a run gets an HTML copy for the report. CSV goes
through pandas (every cell kept as written, empty cells empty); Markdown through the
``markdown`` package with its tables extension.
"""

import html
import json
from pathlib import Path

import pandas as pd
from _helpers import mock_snakemake, run

from cradle.io.datasets import write_text
from cradle.report.tables import html_table

STYLE = """
body { font-family: sans-serif; font-size: 14px; margin: 1em; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #eee; }
code { font-size: 90%; }
"""


def render(source: Path, title: str) -> str:
    """The HTML page of ``source`` (``.csv`` or ``.md``), titled ``title``."""
    if source.suffix == ".csv":
        table = pd.read_csv(source, dtype=str, keep_default_na=False)
        body = f"<h1>{html.escape(title)}</h1>\n" + html_table(table)
    elif source.suffix == ".md":
        import markdown

        body = markdown.markdown(source.read_text(encoding="utf-8"), extensions=["tables", "fenced_code"])
    else:
        raise ValueError(f"{source}: expected a .csv or .md file")
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
        f"{body}\n<p><small>source: <code>{html.escape(str(source))}</code></small></p>\n</body>\n</html>\n"
    )


def main(snakemake, log):
    titles = json.loads(snakemake.params.titles)
    for name, title in titles.items():
        source, target = snakemake.input[name], snakemake.output[name]
        page = render(Path(source), title)
        write_text(page, target)
        log.info(f"{source} -> {target} ({len(page)} characters)")


if __name__ == "__main__":
    run(main, globals().get("snakemake") or mock_snakemake("report_tables"))
