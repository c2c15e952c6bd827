"""docs/ and the README: every table with figures is a generated block, and every block is what the data gives.

A block lies between ``<!-- generated: KIND ARG; ... -->`` and ``<!-- end of generated: KIND ARG -->`` (the
README's verdict block between its own markers) and is written by ``python -m nlhinf docs results`` from the
bench data committed in ``benchmarks/`` (or, for the scenario and bound tables, from the shipped scenario files).
"""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: A figure: a decimal, a percentage, a power of ten or a number in scientific notation (an equation's or a
#: section's number, a count like "2-link" or a name in `code` is not one).
FIGURE = re.compile(r"\d[.,]\d|\d\s?%|\d[eE][-+]?\d|10[⁰¹²³⁴⁵⁶⁷⁸⁹⁻]|\d·10")
#: What is cut from a cell before looking for figures: code spans and the paper's section, equation, figure
#: and table numbers ("Section 5.2").
NOT_FIGURES = re.compile(r"`[^`]*`|\b(?:Sections?|eqs?\.|Fig(?:ure)?s?\.?|Tables?) \(?[\d.]+\)?")


def _outside_blocks(text: str) -> str:
    """``text`` with every generated block (the README's verdict block included) cut out."""
    from nlhinf.io.docs import BEGIN, END

    text = re.sub(re.escape(BEGIN) + ".*?" + re.escape(END), "", text, flags=re.S)
    return re.sub(r"<!-- generated: (.*?);.*?<!-- end of generated: \1 -->", "", text, flags=re.S)


def hand_tables_with_figures(text: str) -> list[str]:
    """The rows of markdown tables outside generated blocks whose cells (code spans left out) hold a figure."""
    rows = [line.strip() for line in _outside_blocks(text).splitlines() if re.match(r"\s{0,3}\|", line)]
    return [row for row in rows if not set(row) <= set("|-: ") and FIGURE.search(NOT_FIGURES.sub("", row))]


def test_the_figure_check_flags_a_typed_table_and_passes_a_generated_one():
    from nlhinf.io.docs import BEGIN, END

    typed = "| ratio | joint 1 |\n|---|---|\n| NL PID / NL PD | 0.444 (0.349–0.530) |\n"
    assert hand_tables_with_figures(typed) == ["| NL PID / NL PD | 0.444 (0.349–0.530) |"]
    assert hand_tables_with_figures("  | a | 12 % |\n") == ["| a | 12 % |"]  # indented in a bullet too
    assert hand_tables_with_figures("| eq. (19) | Section 5.2, Figure 7, `rm10.xml`, 2-link |\n") == []
    generated = f"<!-- generated: summary; by x -->\n{typed}<!-- end of generated: summary -->\n"
    assert hand_tables_with_figures(generated + f"{BEGIN}\n{typed}{END}\n") == []


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_every_table_with_figures_lies_in_a_generated_block(page):
    assert hand_tables_with_figures(page.read_text()) == []


def test_every_generated_block_is_what_the_committed_bench_data_gives():
    """A hand edit of a generated table (or a change of the code behind it) fails here until
    `python -m nlhinf docs results` is rerun after `make bench`."""
    from nlhinf.io.docs import RESULTS, Bench, block, blocks_in

    bench = Bench(json.loads(RESULTS.read_text()))
    found = []
    for page in PAGES[1:]:
        text = page.read_text()
        for key in blocks_in(text):
            assert block(key, bench) in text, (page.name, key)
            found.append(key)
    kinds = {key.split()[0] for key in found}
    assert {"summary", "scenario", "ablation", "robustness", "scenarios", "bounds", "verdicts"} <= kinds, kinds
    assert "performance" in kinds, kinds


def _results_folder(tmp_path: Path) -> Path:
    """A results folder as bench writes it, with two seeds of two_link's NL PD and NL PID."""
    import nlhinf.io.docs as docs

    from .test_report import _hand_sweep

    sweep = _hand_sweep([0.4, 0.5])
    results = tmp_path / "results"
    results.mkdir()
    docs.write_verdicts(sweep, None, results)
    runs = []
    for r in sweep.rows:
        row = r.to_json()
        row["metrics"]["steady_state_error"] = {"shoulder": 0.01, "elbow": 0.02}
        runs.append(row)
    (results / "summary.json").write_text(json.dumps({"seeds": {"two_link": [0, 1]}, "runs": runs}))
    return results


def _sandbox(tmp_path, monkeypatch, readme_text: str):
    """A results folder, and the committed data, README and docs/ of a checkout, all under tmp_path."""
    import nlhinf.io.docs as docs

    results = _results_folder(tmp_path)
    monkeypatch.setattr(docs, "VERDICTS", tmp_path / "verdicts.json")
    monkeypatch.setattr(docs, "RESULTS", tmp_path / "results.json")
    (tmp_path / "baseline.json").write_text("{}")  # what marks benchmarks/ as a source checkout's
    readme = tmp_path / "README.md"
    readme.write_text(readme_text)
    pages = tmp_path / "docs"
    pages.mkdir()
    return results, readme, pages


def test_docs_rewrites_the_blocks_of_every_page_and_nothing_around_them(tmp_path, monkeypatch, capsys):
    import nlhinf.io.docs as docs
    from nlhinf.io.cli import main

    results, readme, pages = _sandbox(tmp_path, monkeypatch, f"# t\n\n{docs.BEGIN}\n{docs.END}\n")
    key = "scenario two_link"
    page = pages / "results.md"
    stale = f"<!-- generated: {key}; old -->\n| stale | 0.5 |\n<!-- end of generated: {key} -->"
    page.write_text(f"# r\n\nbefore\n\n{stale}\n\nafter\n")
    assert main(["docs", str(results), "--readme", str(readme), "--docs", str(pages)]) == 0
    text = page.read_text()
    assert text.startswith("# r\n\nbefore\n\n") and text.endswith("\n\nafter\n") and "stale" not in text
    data = json.loads((tmp_path / "results.json").read_text())
    assert [r[:4] for r in data["runs"]] == [["two_link", c, s, "ok"] for s in (0, 1) for c in ("nlpd", "nlpid")]
    assert docs.block(key, data) in text
    assert "| NL PID / NL PD | 0.400 (one seed)" not in text and "| NL PID / NL PD | 0.450" in text  # median of 2
    assert "results.md" in capsys.readouterr().out


def test_an_unknown_block_kind_or_a_results_folder_without_summary_is_one_line_exit_2(tmp_path, monkeypatch, capsys):
    import nlhinf.io.docs as docs
    from nlhinf.io.cli import main

    results, readme, pages = _sandbox(tmp_path, monkeypatch, f"{docs.BEGIN}\n{docs.END}\n")
    (pages / "a.md").write_text("<!-- generated: nonsense x; y -->\n<!-- end of generated: nonsense x -->\n")
    assert main(["docs", str(results), "--readme", str(readme), "--docs", str(pages)]) == 2
    err = capsys.readouterr().err
    assert "unknown generated block 'nonsense x'" in err and err.count("\n") == 1
    (results / "summary.json").unlink()
    assert main(["docs", str(results), "--readme", str(readme), "--docs", str(pages)]) == 2
    err = capsys.readouterr().err
    assert "summary.json not found" in err and err.count("\n") == 1


def test_docs_committed_rewrites_the_blocks_from_the_committed_data_and_copies_nothing(tmp_path, monkeypatch, capsys):
    import nlhinf.io.docs as docs
    from nlhinf.io.cli import main

    results, readme, pages = _sandbox(tmp_path, monkeypatch, f"{docs.BEGIN}\n{docs.END}\n")
    assert main(["docs", str(results), "--readme", str(readme), "--docs", str(pages)]) == 0
    committed = (tmp_path / "results.json").read_text()
    page = pages / "a.md"
    page.write_text("<!-- generated: summary; x -->\n| hand | 0.1 |\n<!-- end of generated: summary -->\n")
    (results / "summary.json").unlink()  # --committed reads nothing of the results folder
    assert main(["docs", "--committed", "--readme", str(readme), "--docs", str(pages)]) == 0
    assert "| hand |" not in page.read_text() and "| `two_link` | 2 |" in page.read_text()
    assert (tmp_path / "results.json").read_text() == committed
    capsys.readouterr()
    for argv in (["docs"], ["docs", str(results), "--committed"]):
        assert main([*argv, "--readme", str(readme), "--docs", str(pages)]) == 2
        assert capsys.readouterr().err.count("\n") == 1


def test_a_pipe_inside_a_generated_cell_is_escaped_so_that_the_row_keeps_its_columns():
    from nlhinf.io.docs import escape_pipes

    table = "| a | b |\n|---|---|\n| phi on ||qd|| | 0.5 |"
    out = escape_pipes(table)
    assert out.splitlines()[2] == r"| phi on \|\|qd\|\| | 0.5 |" and out.splitlines()[:2] == table.splitlines()[:2]
    assert [len(re.split(r"(?<!\\)\|", row)) for row in out.splitlines()] == [4, 4, 4]


def test_docs_committed_rewrites_a_performance_block_from_performance_json(tmp_path, monkeypatch, capsys):
    """The performance blocks read benchmarks/performance.json (tests/test_performance_docs.py checks their
    figures); a rerun of the driver shows in the page after ``docs --committed``."""
    import nlhinf.io.docs as docs
    from nlhinf.io.cli import main

    from .test_performance_docs import performance

    results, readme, pages = _sandbox(tmp_path, monkeypatch, f"{docs.BEGIN}\n{docs.END}\n")
    assert main(["docs", str(results), "--readme", str(readme), "--docs", str(pages)]) == 0
    monkeypatch.setattr(docs, "PERFORMANCE", tmp_path / "performance.json")
    page = pages / "performance.md"
    page.write_text(
        "<!-- generated: performance drake; x -->\n| hand | 9.9 |\n<!-- end of generated: performance drake -->\n"
    )
    assert main(["docs", "--committed", "--readme", str(readme), "--docs", str(pages)]) == 0
    assert "| hand |" not in page.read_text() and "Not measured yet" in page.read_text()
    (tmp_path / "performance.json").write_text(json.dumps(performance(drake=20.0)))
    assert main(["docs", "--committed", "--readme", str(readme), "--docs", str(pages)]) == 0
    text = page.read_text()
    assert "batched: 5.50× Drake's fastest, target ≥ 5×: **met**" in text
    assert docs.block("performance drake", docs.Bench({})) in text
    capsys.readouterr()
