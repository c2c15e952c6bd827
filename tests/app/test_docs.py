"""docs/ and the README: every table with figures is a generated block, and every block is what the data gives.

A block lies between ``<!-- generated: KIND ARG; ... -->`` and ``<!-- end of generated: KIND ARG -->`` (the
README's verdict block between its own markers) and is written by ``python -m nlhinf docs results`` from the
bench data committed in ``benchmarks/data/`` (or, for the scenario and bound tables, from the shipped scenario files).
"""

import json
import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent.parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]

#: A figure: a decimal, a percentage, a power of ten or a number in scientific notation (an equation's or a
#: section's number, a count like "2-link" or a name in `code` is not one).
FIGURE = re.compile(r"\d[.,]\d|\d\s?%|\d[eE][-+]?\d|10[⁰¹²³⁴⁵⁶⁷⁸⁹⁻]|\d·10")
#: What is cut from a cell before looking for figures: code spans and the paper's section, equation, figure
#: and table numbers ("Section 5.2").
NOT_FIGURES = re.compile(r"`[^`]*`|\b(?:Sections?|eqs?\.|Fig(?:ure)?s?\.?|Tables?) \(?[\d.]+\)?")


def _outside_blocks(text: str) -> str:
    """``text`` with every generated block (the README's verdict block included) cut out."""
    from nlhinf.app.docs import BEGIN, END

    text = re.sub(re.escape(BEGIN) + ".*?" + re.escape(END), "", text, flags=re.S)
    text = re.sub(r"<!-- generated: fig (\S+) -->.*?<!-- end of generated: fig \1 -->", "", text)
    return re.sub(r"<!-- generated: (.*?);.*?<!-- end of generated: \1 -->", "", text, flags=re.S)


def hand_tables_with_figures(text: str) -> list[str]:
    """The rows of markdown tables outside generated blocks whose cells (code spans left out) hold a figure."""
    rows = [line.strip() for line in _outside_blocks(text).splitlines() if re.match(r"\s{0,3}\|", line)]
    return [row for row in rows if not set(row) <= set("|-: ") and FIGURE.search(NOT_FIGURES.sub("", row))]


def test_the_figure_check_flags_a_typed_table_and_passes_a_generated_one():
    from nlhinf.app.docs import BEGIN, END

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
    from nlhinf.app.docs import RESULTS, Bench, block, blocks_in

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


def _results_folder(tmp_path: Path, bench_folder: Path) -> Path:
    """A copy of a complete bench (the ``bench_folder`` fixture: two_link, seeds 0 and 1, NL PD and NL PID)."""
    import shutil

    results = tmp_path / "results"
    shutil.copytree(bench_folder, results)
    return results


def _sandbox(tmp_path, monkeypatch, readme_text: str, bench_folder: Path):
    """A results folder, and the committed data, README and docs/ of a checkout, all under tmp_path."""
    import nlhinf.app.docs as docs

    results = _results_folder(tmp_path, bench_folder)
    monkeypatch.setattr(docs, "VERDICTS", tmp_path / "verdicts.json")
    monkeypatch.setattr(docs, "RESULTS", tmp_path / "results.json")
    (tmp_path / "baseline.json").write_text("{}")  # what marks benchmarks/data/ as a source checkout's
    readme = tmp_path / "README.md"
    readme.write_text(readme_text)
    pages = tmp_path / "docs"
    pages.mkdir()
    return results, readme, pages


def test_docs_rewrites_the_blocks_of_every_page_and_nothing_around_them(tmp_path, monkeypatch, capsys, bench_folder):
    import nlhinf.app.docs as docs
    from nlhinf.app.cli import main

    results, readme, pages = _sandbox(tmp_path, monkeypatch, f"# t\n\n{docs.BEGIN}\n{docs.END}\n", bench_folder)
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
    assert "(one seed)" not in text and "| NL PID / NL PD | " in text  # the median of two seeds
    assert "results.md" in capsys.readouterr().out


def test_an_unknown_block_kind_or_a_results_folder_without_summary_is_one_line_exit_2(
    tmp_path, monkeypatch, capsys, bench_folder
):
    import nlhinf.app.docs as docs
    from nlhinf.app.cli import main

    results, readme, pages = _sandbox(tmp_path, monkeypatch, f"{docs.BEGIN}\n{docs.END}\n", bench_folder)
    (pages / "a.md").write_text("<!-- generated: nonsense x; y -->\n<!-- end of generated: nonsense x -->\n")
    assert main(["docs", str(results), "--readme", str(readme), "--docs", str(pages)]) == 2
    err = capsys.readouterr().err
    assert "unknown generated block 'nonsense x'" in err and err.count("\n") == 1
    (results / "summary.json").unlink()
    assert main(["docs", str(results), "--readme", str(readme), "--docs", str(pages)]) == 2
    err = capsys.readouterr().err
    assert "summary.json not found" in err and err.count("\n") == 1


def test_docs_committed_rewrites_the_blocks_from_the_committed_data_and_copies_nothing(
    tmp_path, monkeypatch, capsys, bench_folder
):
    import nlhinf.app.docs as docs
    from nlhinf.app.cli import main

    results, readme, pages = _sandbox(tmp_path, monkeypatch, f"{docs.BEGIN}\n{docs.END}\n", bench_folder)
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
    from nlhinf.table import Table

    out = Table(("a", "b"), (("phi on ||qd||", "0.5"),)).markdown()
    assert out.splitlines() == ["| a | b |", "|---|---|", r"| phi on \|\|qd\|\| | 0.5 |"]
    assert [len(re.split(r"(?<!\\)\|", row)) for row in out.splitlines()] == [4, 4, 4]


def test_docs_committed_rewrites_a_performance_block_from_performance_json(tmp_path, monkeypatch, capsys, bench_folder):
    """The performance blocks read benchmarks/data/performance.json (tests/analysis/test_performance_docs.py checks
    their figures); a rerun of the driver shows in the page after ``docs --committed``."""
    import nlhinf.app.docs as docs
    from nlhinf.app.cli import main

    from ..analysis.test_performance_docs import performance

    results, readme, pages = _sandbox(tmp_path, monkeypatch, f"{docs.BEGIN}\n{docs.END}\n", bench_folder)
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
    assert (
        "Against Drake's fastest (Drake, C++ Euler" in text and "batched (per core) 5.50×, target ≥ 3×: **met**" in text
    )
    assert docs.block("performance drake", docs.Bench({})) in text
    capsys.readouterr()


# ----------------------------------------------------------------------------------------------------------
# docs checks the bench before it writes: anything but a complete bench of this code is one line, exit 2, and
# every file of the checkout byte for byte as it was


def _checkout(tmp_path, monkeypatch, bench_folder):
    """A sandbox checkout whose committed data and pages ``docs`` has written once from the bench: its files."""
    import nlhinf.app.docs as docs
    from nlhinf.app.cli import main

    results, readme, pages = _sandbox(tmp_path, monkeypatch, f"# t\n\n{docs.BEGIN}\n{docs.END}\n", bench_folder)
    (pages / "r.md").write_text(
        "<!-- generated: scenario two_link; x -->\n<!-- end of generated: scenario two_link -->\n"
    )
    argv = ["docs", str(results), "--readme", str(readme), "--docs", str(pages)]
    assert main(argv) == 0
    return results, argv, [tmp_path / "verdicts.json", tmp_path / "results.json", readme, pages / "r.md"]


def _rewrite_summary(results: Path, edit) -> None:
    data = json.loads((results / "summary.json").read_text())
    edit(data)
    (results / "summary.json").write_text(json.dumps(data, indent=1))


def _drop_last_journal_line(results: Path) -> None:
    lines = (results / "runs.jsonl").read_text().splitlines(keepends=True)
    (results / "runs.jsonl").write_text("".join(lines[:-1]))


def _tamper_journal(results: Path) -> None:
    text = (results / "runs.jsonl").read_text()
    (results / "runs.jsonl").write_text(text.replace('"status": "ok"', '"status": "diverged"', 1))


def _other_code(results: Path) -> None:
    from nlhinf.sweep.journal import row_checksum

    rows = [json.loads(line) for line in (results / "runs.jsonl").read_text().splitlines()]
    for row in rows:
        row["code"] = "0123456789abcdef"
        row["checksum"] = row_checksum(row)
    (results / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    _rewrite_summary(results, lambda d: [r.update(code="0123456789abcdef") for r in d["runs"]])


def _first_peak(d: dict) -> None:
    d["runs"][0]["metrics"]["peak_error"]["shoulder"] *= 1.001


def _edit_verdicts_nominal(results: Path, edit) -> None:
    data = json.loads((results / "verdicts.json").read_text())
    edit(data["nominal"]["two_link"]["runs"])
    (results / "verdicts.json").write_text(json.dumps(data))


def _scale_first_nominal_peak(runs: list) -> None:
    runs[0][3]["shoulder"] *= 1.001


def _nominal_rows_of_the_drawn_plant(results: Path) -> None:
    """nominal.jsonl's rows relabelled as runs of two_link's own (perturbed) plants, checksums made good."""
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.sweep.journal import row_checksum

    rows = [json.loads(line) for line in (results / "nominal.jsonl").read_text().splitlines()]
    for row in rows:
        row["scenario_hash"] = load_scenario("two_link").content_hash
        row["checksum"] = row_checksum(row)
    (results / "nominal.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))


#: Folders ``docs`` refuses: how each is made from a complete bench, and what its line says.
REFUSED = {
    "tampered_nominal_verdicts": (
        lambda r: _edit_verdicts_nominal(r, _scale_first_nominal_peak),
        "verdicts.json's nominal-plant run ('two_link', 'nlpd', 0) is not nominal.jsonl's",
    ),
    "nominal_run_missing": (
        lambda r: _edit_verdicts_nominal(r, lambda runs: runs.pop()),
        "verdicts.json lacks the nominal-plant run of nlpid on two_link",
    ),
    "no_nominal_journal": (lambda r: (r / "nominal.jsonl").unlink(), "no journal (nominal.jsonl)"),
    "nominal_journal_of_the_drawn_plants": (_nominal_rows_of_the_drawn_plant, "the nominal plant of its scenario"),
    "tampered_summary": (lambda r: _rewrite_summary(r, _first_peak), "is not the journal's"),
    "tampered_journal": (_tamper_journal, "fails its checksum"),
    "tampered_verdicts": (
        lambda r: (r / "verdicts.json").write_text((r / "verdicts.json").read_text().replace("0.", "0.9", 1)),
        "verdicts.json's run",
    ),
    "partial": (lambda r: (r / "verdicts.json").unlink(), "verdicts.json not found"),
    "verdicts_without_a_claimed_scenario": (
        lambda r: (r / "verdicts.json").write_text(
            json.dumps({**json.loads((r / "verdicts.json").read_text()), "sweep": {}})
        ),
        "verdicts.json lacks the runs of two_link",
    ),
    "interrupted": (
        lambda r: (_drop_last_journal_line(r), _rewrite_summary(r, lambda d: d.update(interrupted=True))),
        "interrupted",
    ),
    "journal_incomplete": (_drop_last_journal_line, "is not the journal's"),
    "seed_missing": (lambda r: _rewrite_summary(r, lambda d: d["seeds"]["two_link"].append(2)), "each of its seeds"),
    "other_code": (_other_code, "this checkout is"),
    "no_journal": (lambda r: (r / "runs.jsonl").unlink(), "no journal"),
}


@pytest.mark.parametrize("case", REFUSED)
def test_docs_refuses_anything_but_a_complete_bench_of_this_code_in_one_line_and_touches_no_file(
    case, tmp_path, monkeypatch, capsys, bench_folder
):
    from nlhinf.app.cli import main

    results, argv, files = _checkout(tmp_path, monkeypatch, bench_folder)
    before = {f: f.read_bytes() for f in files}
    spoil, said = REFUSED[case]
    spoil(results)
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and said in err and "nothing was written" in err, err
    assert {f: f.read_bytes() for f in files} == before
    assert not list(tmp_path.glob(".*.partial")) and not list((tmp_path / "docs").glob(".*.partial"))


def test_a_recording_whose_bytes_are_not_the_journals_is_refused(tmp_path, monkeypatch, capsys, bench_folder):
    """Where the journal has a recording's SHA-256 the file must still have it (a rerecorded or edited MCAP)."""
    import hashlib

    from nlhinf.app.bench_check import verify_bench
    from nlhinf.sweep.journal import row_checksum

    results = _results_folder(tmp_path, bench_folder)
    mcap = results / "runs" / "two_link" / "nlpd-seed0000.mcap"
    mcap.parent.mkdir(parents=True)
    mcap.write_bytes(b"a recording")
    rows = [json.loads(line) for line in (results / "runs.jsonl").read_text().splitlines()]
    row = next(r for r in rows if (r["controller"], r["seed"]) == ("nlpd", 0))
    row.update(mcap="runs/two_link/nlpd-seed0000.mcap", mcap_sha256=hashlib.sha256(b"a recording").hexdigest())
    row["checksum"] = row_checksum(row)
    (results / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    job = ("two_link", "nlpd", 0)
    _rewrite_summary(
        results,
        lambda d: [r.update(mcap=row["mcap"]) for r in d["runs"] if (r["scenario"], r["controller"], r["seed"]) == job],
    )
    verify_bench(results)
    mcap.write_bytes(b"another one")
    with pytest.raises(ValueError, match="not the one the journal filed"):
        verify_bench(results)


def test_replace_all_stages_every_file_before_it_renames_one(tmp_path, monkeypatch):
    import os

    import nlhinf.atomic as atomic

    a, b = tmp_path / "a", tmp_path / "b"
    a.write_text("old a")
    b.write_text("old b")
    real_open = os.open

    def full_disk(path, *args, **kwargs):
        if Path(path).name.startswith(".b."):
            raise OSError(28, "No space left on device")
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(os, "open", full_disk)
    with pytest.raises(OSError):
        atomic.replace_all({a: "new a", b: "new b"})
    assert (a.read_text(), b.read_text()) == ("old a", "old b") and sorted(p.name for p in tmp_path.iterdir()) == [
        "a",
        "b",
    ]
    monkeypatch.setattr(os, "open", real_open)
    atomic.replace_all({a: "new a", b: "new b"})
    assert (a.read_text(), b.read_text()) == ("new a", "new b")


def test_docs_notes_other_library_versions_and_compares_the_figures_within_the_tolerance(
    tmp_path, monkeypatch, capsys, bench_folder
):
    from nlhinf.app.bench_check import agreement, version_note
    from nlhinf.app.cli import main

    results, argv, files = _checkout(tmp_path, monkeypatch, bench_folder)
    data = json.loads(files[1].read_text())
    assert data["versions"].keys() == {"mujoco", "numpy", "scipy", "numba"} and version_note(data, data) is None
    old = json.loads(json.dumps(data))
    old["versions"]["mujoco"] = "4.1.0"
    old["runs"][0][4]["peak_error"][0] *= 1 + 1e-11  # what a MuJoCo release moves
    assert agreement(old, data)[1:] == (0, pytest.approx(1e-11, rel=1e-3))
    assert "of 32 figures they agree" in version_note(old, data) and "1e-9 relative" in version_note(old, data)
    old["runs"][1][4]["peak_error"][1] *= 1 + 1e-6
    assert "differ in 1 (beyond the tolerance)" in version_note(old, data)
    files[1].write_text(json.dumps(old))
    capsys.readouterr()
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "mujoco 4.1.0" in err and "differ in 1" in err and err.count("\n") == 1


# ----------------------------------------------------------------------------------------------------------
# the sentences that quote a run: fragments rendered from the committed data (nlhinf/app/prose.py)


def _committed():
    from nlhinf.app.docs import RESULTS, VERDICTS, Bench

    return Bench(json.loads(RESULTS.read_text()), json.loads(VERDICTS.read_text()))


def test_every_generated_fragment_of_a_sentence_is_what_the_committed_data_give():
    """A sentence's figure typed over (or data that no longer give it) fails here until `docs --committed`."""
    from nlhinf.app.docs import fragment, fragments_in
    from nlhinf.app.prose import FRAGMENTS

    bench, found = _committed(), set()
    for page in PAGES:
        text = page.read_text()
        for name in fragments_in(text):
            assert fragment(name, bench) in text, (page.name, name)
            found.add(name)
    assert found == set(FRAGMENTS)  # every template is used by a page


#: The sentences issue 30 found false, as the committed data now render them (pinned by value).
TRUE_SENTENCES = {
    "results-rm10.md": [
        "relay runs away: all 32 runs diverge",
        "its median steady-state errors are 2.4–9.0 times those of the NL PID",
        "in 28 of 32 runs on the geared arm and in all 32 without gears",
    ],
    "robustness.md": [
        "Over the profile's seeds, position noise up to 10 mrad (with the true velocity) moves the median peak"
        " errors by −0.9 % to +9.5 % (the largest change the NL PID's at the elbow)",
        "filtered down to 50 Hz moves the median peak errors by −20.2 % to +1.2 %",
        "at every level and joint but the shoulder and elbow at a delay of 3 periods; the elbow at deviations of"
        " ±40, ±60, ±80 %",
        "×2.11 at ±60 %",
    ],
    "design.md": ["12–31 on the 29 of the printed design's 32 seeds that hold"],
}


@pytest.mark.parametrize("page", TRUE_SENTENCES)
def test_the_sentences_issue_30_found_false_now_say_what_the_data_give(page):
    text = re.sub(r"\s+", " ", re.sub(r"<!-- [^>]* -->", "", (ROOT / "docs" / page).read_text()))
    for sentence in TRUE_SENTENCES[page]:
        assert sentence in text
    assert "all 16 runs" not in text and "2–20 times" not in text and "3.8 %" not in text and "16–28" not in text


def _edited(edit) -> object:
    from nlhinf.app.docs import Bench

    bench = _committed()
    data = json.loads(json.dumps(bench.data))
    edit(data)
    return Bench(data, bench.verdicts)


def _scale_steady(data: dict) -> None:
    for r in data["runs"]:
        if r[:2] == ["rm10_rule", "nlpd"]:
            r[4]["steady_state_error"] = [3 * x for x in r[4]["steady_state_error"]]


def _scale_profile(data: dict) -> None:
    rows = data["robustness"]["two_link"]["median_peak_error"]
    row = next(r for r in rows if (r["axis"], r["level"], r["controller"]) == ("noise", 0.01, "nlpid"))
    row["value"] = [v * 1.5 for v in row["value"]]


@pytest.mark.parametrize(
    ("edit", "page", "name"),
    [(_scale_steady, "results-rm10.md", "rm10-nlpd-steady"), (_scale_profile, "robustness.md", "two-link-noise")],
)
def test_editing_one_number_of_the_data_changes_the_sentence_that_quotes_it(edit, page, name):
    from nlhinf.app.docs import blocks_text, fragment

    text = (ROOT / "docs" / page).read_text()
    bench = _edited(edit)
    new = blocks_text(text, bench)
    assert new != text and fragment(name, _committed()) in text and fragment(name, bench) in new
    assert fragment(name, bench) not in text


def test_the_rm10_wrist_span_is_read_from_each_wrist_joint_the_first_one_included():
    """The RNL PID's wrist span on the RM-10 runs over joints 4 to 6: lowering the RNL PID's peaks at joint 4
    alone (the first wrist joint, not one of the three heavy joints the sentence names one by one) moves the
    span; at joint 5 too, where it ends."""
    from nlhinf.app.docs import fragment

    def lower(joint):
        def edit(data):
            for r in data["runs"]:
                if r[:2] == ["rm10_rule", "rnlpid"]:
                    r[4]["peak_error"][joint] *= 0.1

        return edit

    plain = fragment("rm10-rnlpid-helps", _committed())
    assert "at the wrist" in plain
    for joint in (3, 4, 5):
        edited = fragment("rm10-rnlpid-helps", _edited(lower(joint)))
        assert edited != plain and edited.split(", and ")[0] == plain.split(", and ")[0], joint


def test_an_unknown_fragment_is_one_line():
    from nlhinf.app.docs import blocks_text

    with pytest.raises(ValueError, match="unknown generated fragment 'nonsense'"):
        blocks_text("a <!-- generated: fig nonsense -->x<!-- end of generated: fig nonsense --> b", {})


def test_the_torque_sentence_renders_from_the_runs_once_the_data_carry_their_torques():
    """Data without peak |τ| (a bench before results.json carried it): the sentence says so rather than a
    figure; with them, the figures are the medians' spreads."""
    from nlhinf.app.prose import fragment_text

    def without(data):
        for r in data["runs"]:
            r[4].pop("peak_torque", None), r[4].pop("torque_variation", None)

    assert "not in the committed data" in fragment_text("two-link-torque", _edited(without))

    def torques(data):
        for r in data["runs"]:
            law = ["pid", "nlpd", "nlpid", "rnlpid"].index(r[1])
            r[4]["peak_torque"] = [10.0 * (1 + 0.01 * law), 5.0]
            r[4]["torque_variation"] = [2.0 * (1 + 0.05 * law), 1.0]

    text = fragment_text("two-link-torque", _edited(torques))
    assert text.startswith("The median peak |τ| of the four controllers differ by at most 3.0 % at each joint")
    assert text.endswith("within 15 % of the others' (no chatter with the rule's ε)")


def test_bit_for_bit_names_the_library_versions_of_the_data():
    from nlhinf.app.prose import fragment_text

    assert "predate their record" in fragment_text("versions", _edited(lambda d: d.pop("versions", None)))
    versions = {"mujoco": "4.1.0", "numpy": "2.3.0", "scipy": "1.16.0"}
    text = fragment_text("versions", _edited(lambda d: d.update(versions=versions)))
    assert "(the committed data's are mujoco 4.1.0, numpy 2.3.0, scipy 1.16.0)" in text
    assert text.startswith("bit for bit under the same MuJoCo, NumPy, SciPy and Numba versions")
    assert text.endswith("`docs` compares the figures within 1e-9 relative")


# ----------------------------------------------------------------------------------------------------------
# the figures typed in the results pages' prose: each a constant, or a run's figure the committed data lack

#: A number in prose (a version, a decimal, a count, a power of ten).
_NUMBER = re.compile(r"(?<![\w.])[−-]?\d+(?:[.,]\d+)*(?:e[-+−]?\d+)?(?:·10[⁰¹²³⁴⁵⁶⁷⁸⁹⁻]+)?")

#: Per page, the numbers its prose types outside generated text: the paper's figures, the scenarios' parameters,
#: the statistics' coverage, section numbers, test tolerances, design-check and model constants. A run's figure
#: is never among them (the bench's data, and the studies beside it, nlhinf/app/studies.py, are rendered by
#: nlhinf/app/prose.py); a new number fails here until it is generated or declared.
TYPED = {
    "results-rm10.md": "0 1 2 4 19 20 32 40 50 95 98 −8 1000 6.25 0.082",
    "results-two-link.md": "0 1 2 5 7 31 32 50 83 95 98 0.5 −60 0.01 0.074",
    "robustness.md": "0 1 2 3 4 5 8 10 16 20 50 60 120 600 3.4·10⁶ 0.239 0.314 0.2696 8.8e-7 6.8e-10 1.6031873",
    "design.md": "0 1 2 3 4 5 6 10 11 12 17 18 19 20 23 25 29 30 31 32 40 41 50 60 64 79 95 −1 0.1 0.2 0.3 0.5"
    " 0.9 110 134 160 200 256 5.1 5.2 9.1 −20 −70 0.01 0.05 0.14 0.34 1e-4 4.98 0.074 0.091 0.736 1.035"
    " 1.134 1.603 26.70 3·10⁵ 6.505 0.7053 26.683 3.5981 −7·10⁴ 2.7·10⁵",
}


def typed_numbers(text: str) -> set[str]:
    """The numbers of a page's prose outside generated text, code, links, headings and indented blocks."""
    text = re.sub(r"```.*?```", "", _outside_blocks(text), flags=re.S)
    text = re.sub(r"!\[[^\]]*\]", "", re.sub(r"\]\([^)]*\)", "]", re.sub(r"`[^`]*`", "", text)))
    lines = [line for line in text.splitlines() if not line.startswith(("    ", "#"))]
    return set(_NUMBER.findall("\n".join(lines)))


@pytest.mark.parametrize("page", TYPED)
def test_every_number_typed_in_a_results_page_is_a_declared_constant(page):
    new = typed_numbers((ROOT / "docs" / page).read_text()) - set(TYPED[page].split())
    assert not new, f"{page} types {sorted(new)}: generate them from the data (nlhinf/app/prose.py) or declare them"


def test_the_typed_number_check_sees_a_typed_figure_and_not_a_generated_one():
    typed = "The RNL PID lowers it by 77 % on 29 seeds (`check --seeds 4`, [x](a-1.md)).\n"
    assert typed_numbers(typed) == {"77", "29"}
    assert typed_numbers("<!-- generated: fig a -->by 77 %<!-- end of generated: fig a --> of it\n") == set()


def test_a_robustness_profile_with_a_run_missing_is_refused(tmp_path, bench_folder):
    """A profile's journal must hold every controller on every seed of each level, the plain level once."""
    from nlhinf.app.bench_check import verify_bench
    from nlhinf.sweep.journal import row_checksum

    results = _results_folder(tmp_path, bench_folder)
    profile = results / "robustness" / "two_link"
    profile.mkdir(parents=True)
    (profile / ".nlhinf-results").write_text("bench-profile")  # a profile the bench made (bench_profiles)
    failures = [
        {"axis": "delay", "level": lv, "controller": c, "value": [0, 1]} for lv in (0.0, 1.0) for c in ("nlpd", "nlpid")
    ]
    spec = {"scenario": "two_link", "seeds": [0], "levels": {"delay": [0.0, 1.0]}, "failures": failures}
    (profile / "robustness.json").write_text(json.dumps(spec))
    rows = [json.loads(line) for line in (results / "runs.jsonl").read_text().splitlines()]
    runs = []
    for level in (0, 1):
        for row in (r for r in rows if r["seed"] == 0):
            runs.append({**row, "scenario": f"two_link-delay-{level}"})
            runs[-1]["checksum"] = row_checksum(runs[-1])
    (profile / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in runs))
    verify_bench(results)
    (profile / "runs.jsonl").write_text("".join(json.dumps(r) + "\n" for r in runs[:-1]))
    with pytest.raises(ValueError, match="the robustness profile two_link holds 3 of its 4 runs"):
        verify_bench(results)


def test_docs_committed_notes_data_of_other_library_versions(tmp_path, monkeypatch, capsys, bench_folder):
    from nlhinf.app.bench_check import environment_note
    from nlhinf.app.cli import main

    results, argv, files = _checkout(tmp_path, monkeypatch, bench_folder)
    data = json.loads(files[1].read_text())
    assert environment_note(data) is None and environment_note({}) is None
    data["versions"]["mujoco"] = "4.1.0"
    files[1].write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["docs", "--committed", *argv[2:]]) == 0
    err = capsys.readouterr().err
    assert err.startswith("note: the committed data ran under mujoco 4.1.0,") and err.count("\n") == 1
    assert err.rstrip().endswith("within 1e-9 relative, not bit for bit")


def test_a_bench_that_lacks_a_scenario_a_page_reads_is_one_line_and_touches_no_file(
    tmp_path, monkeypatch, capsys, bench_folder
):
    from nlhinf.app.cli import main

    results, argv, files = _checkout(tmp_path, monkeypatch, bench_folder)
    page = tmp_path / "docs" / "paper.md"
    page.write_text(
        "<!-- generated: scenario two_link_paper; x -->\n<!-- end of generated: scenario two_link_paper -->\n"
    )
    before = {f: f.read_bytes() for f in [*files, page]}
    capsys.readouterr()
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "paper.md reads 'two_link_paper'" in err and "nothing was written" in err
    assert {f: f.read_bytes() for f in before} == before


def test_the_version_note_counts_every_run_metric_and_figure_only_one_side_has():
    """agreement walks both extracts: a run, a metric or a joint only one side has and a figure finite on one
    side only each count as one beyond the tolerance; figures not finite on both sides are not compared."""
    from nlhinf.app.bench_check import agreement

    run = lambda seed, peaks, status="ok": ["two_link", "nlpd", seed, status, {"peak_error": peaks}]  # noqa: E731
    old = {"runs": [run(0, [0.1, 0.2]), run(1, [0.1, 0.2])]}
    assert agreement(old, old) == (4, 0, 0.0)
    assert agreement(old, {"runs": [run(0, [0.1, None])]}) == (2, 2, 0.0)  # seed 1 missing; a finite figure lost
    assert agreement(old, {"runs": [run(0, [0.1]), run(1, [0.1, 0.2])]}) == (2, 1, 0.0)  # a joint dropped
    assert agreement(old, {"runs": [run(0, [0.1, 0.2]), run(1, [0.1, 0.2], "diverged")]})[1] == 1
    assert agreement({"runs": [run(0, [None, 0.2])]}, {"runs": [run(0, [None, 0.2 * (1 + 2e-9)])]})[:2] == (1, 1)


def test_only_the_benchs_own_profiles_feed_the_docs_each_in_the_folder_of_its_scenario(tmp_path):
    """bench_profiles: a profile another command left under robustness/ (marker "profile", which a bench's
    --overwrite keeps) is not read, whatever scenario it names, and sorted order cannot let it replace the
    bench's; a bench profile whose folder is not its scenario's name is refused in one line."""
    from nlhinf.app.bench_check import bench_profiles
    from nlhinf.sweep.journal import MARKER

    def profile(folder: str, kind: str, scenario: str):
        path = tmp_path / "robustness" / folder
        path.mkdir(parents=True)
        (path / MARKER).write_text(kind)
        (path / "robustness.json").write_text(json.dumps({"scenario": scenario}))
        return path / "robustness.json"

    own = profile("two_link", "bench-profile", "two_link")
    profile("zz_mytry", "profile", "two_link")
    assert bench_profiles(tmp_path) == [(own, {"scenario": "two_link"})]
    profile("arm_ur5", "bench-profile", "two_link")
    with pytest.raises(ValueError, match="robustness/arm_ur5 holds 'two_link'"):
        bench_profiles(tmp_path)


def test_a_marker_that_is_a_fifo_is_one_line_not_a_hang(tmp_path):
    """made_by opens the marker without blocking and refuses what is not a regular file (a FIFO blocked the
    open forever)."""
    import os

    from nlhinf.sweep.journal import MARKER, made_by

    os.mkfifo(tmp_path / MARKER)
    with pytest.raises(ValueError, match="not a regular file"):
        made_by(tmp_path)


def test_the_rnl_pid_sentence_takes_its_verbs_from_the_data():
    """rm10-rnlpid-helps: on the committed data it lowers the peak everywhere; with the RNL PID's peak twenty
    times larger at one wrist joint on every seed the wrist part says it changes the error (a signed span);
    with every wrist peak so it says "but raises it by"."""
    from nlhinf.app.prose import fragment_text

    assert "and by " in fragment_text("rm10-rnlpid-helps", _committed())

    def enlarged(joints):
        def edit(data):
            for r in data["runs"]:
                if r[0] == "rm10_rule" and r[1] == "rnlpid" and r[3] == "ok":
                    for j in joints:
                        r[4]["peak_error"][j] *= 20  # far above the NL PID's at that joint

        return edit

    one = fragment_text("rm10-rnlpid-helps", _edited(enlarged([5])))
    assert "at the wrist changes it by" in one and one.endswith("%"), one
    every = fragment_text("rm10-rnlpid-helps", _edited(enlarged([3, 4, 5])))
    assert "but raises it by" in every, every


def test_replace_all_never_writes_through_a_link_at_its_temporary_name(tmp_path):
    """A link planted at a page's temporary name is removed, not followed: its target keeps its bytes and the
    page becomes a regular file with the new text."""
    import os

    from nlhinf.atomic import PARTIAL, replace_all

    victim, page = tmp_path / "victim.txt", tmp_path / "page.md"
    victim.write_text("mine\n")
    page.write_text("old\n")
    (tmp_path / f".page.md.{os.getpid()}{PARTIAL}").symlink_to(victim)
    replace_all({page: "generated\n"})
    assert victim.read_text() == "mine\n" and page.read_text() == "generated\n" and not page.is_symlink()


# ----------------------------------------------------------------------------------------------------------
# the machine line and the studies beside the bench (nlhinf/app/studies.py): rendered from committed data


def test_the_machine_line_says_what_the_data_record_and_nothing_they_lack(bench_folder):
    """Data without a machine record (a bench before it was recorded) name the MuJoCo version alone; with it,
    the CPU, its cores and Python; the committed data's line is theirs."""
    from nlhinf.app.docs import results_data
    from nlhinf.app.prose import fragment_text

    assert fragment_text("machine", _edited(lambda d: d.pop("machine", None))) == "ran under MuJoCo 4.2.0"
    m = _committed().data["machine"]
    want = f"ran on {m['cpu']} ({m['cores']} cores) under Python {m['python']} and MuJoCo 4.2.0"
    assert fragment_text("machine", _committed()) == want
    machine = {"python": "3.11.7", "cpu": "AMD EPYC", "cores": 2}
    text = fragment_text("machine", _edited(lambda d: d.update(machine=machine)))
    assert text == "ran on AMD EPYC (2 cores) under Python 3.11.7 and MuJoCo 4.2.0"
    assert "do not record" in fragment_text("machine", _edited(lambda d: d.pop("versions")))
    data = results_data(bench_folder)  # a bench records the machine beside the versions, and docs keeps it
    assert set(data["machine"]) == {"python", "cpu", "cores"} and data["machine"]["cores"] >= 1


def _edited_study(name: str, edit) -> object:
    from nlhinf.app.docs import Bench
    from nlhinf.app.studies import load_studies

    bench, studies = _committed(), json.loads(json.dumps(load_studies()))
    edit(studies[name])
    return Bench(bench.data, bench.verdicts, studies)


def _row(study: dict, table: str, axis: str, level: float, controller: str) -> dict:
    return next(r for r in study[table] if (r["axis"], r["level"], r["controller"]) == (axis, level, controller))


def test_the_seed_by_seed_check_sentences_are_the_rate_delay_profiles():
    from nlhinf.app.prose import fragment_text

    bench = _committed()
    assert fragment_text("seed-check", bench) == (
        "Of its 352 runs the seed-by-seed check calls 168 unstable: 155 of them fail, 13 finish (frozen radius"
        " 1.002–1.086, worst at the start configuration, which the arm leaves within a fraction of a second)"
    )
    assert fragment_text("seed-misses", bench) == (
        "184 it calls stable one fails: the RNL PID at 300 Hz on seed 0, which diverges at 0.067 s"
    )
    assert fragment_text("box-warns", bench) == (
        "it already warns at 500 Hz (the RNL PID), 400 Hz (every controller) and a delay of 1 period (the RNL"
        " PID), where none of the drawn plants fails"
    )

    def caught(study):  # the miss predicted after all, the first false alarm a failure at t = 0.2 s
        _row(study, "predicted_failing_seeds", "rate", 300.0, "rnlpid")["value"].append(0)
        study["missed"] = []
        study["finished"][0][5] = 0.2

    edited = _edited_study("two_link-rate-delay", caught)
    assert fragment_text("seed-misses", edited) == "183 it calls stable none fails"
    assert "calls 169 unstable: 156 of them fail" in fragment_text("seed-check", edited)
    assert "worst at t = 0.00–0.20 s of the reference" in fragment_text("seed-check", edited)

    def quiet(study):  # the box-wide check silent at 500 Hz, and a failure at 400 Hz for the NL PD
        _row(study, "predicted_unstable", "rate", 500.0, "rnlpid")["value"] = False
        _row(study, "failures", "rate", 400.0, "nlpd")["value"][0] = 1

    text = fragment_text("box-warns", _edited_study("two_link-rate-delay", quiet))
    assert text.startswith("it already warns at 400 Hz (the linear PID, the NL PID and the RNL PID) and a delay")


def test_a_profile_studys_file_is_the_extract_of_what_its_command_writes(tmp_path):
    """The committed profile is profile_extract's output of its command: its keys, the command's table rows
    (ProfileResult.to_json's) and the rows it adds, as a small profile of the same command gives them."""
    import contextlib
    import io

    from nlhinf.analysis.robustness import ProfileResult
    from nlhinf.app.cli import main
    from nlhinf.app.studies import PROFILE_KEYS, STUDIES, load_studies, profile_extract, study_path, study_text

    empty = ProfileResult("x", (), (), {}, {}).to_json()
    assert set(PROFILE_KEYS) <= set(empty)
    out = tmp_path / "profile"
    argv = ["robustness", "two_link", "--axis", "rate=1000,250", "--seeds", "2", "--controllers", "nlpid"]
    with contextlib.redirect_stdout(io.StringIO()):
        assert main([*argv, "--out", str(out)]) == 0
    small = profile_extract(out, " ".join(argv))
    assert all(len(r) == 6 for r in small["finished"]) and all(len(r) == 5 for r in small["missed"])
    for name, study in load_studies().items():
        if "robustness" not in STUDIES[name][1]:
            continue
        assert study["command"] == STUDIES[name][1] and study.keys() == small.keys(), name
        assert study_path(name).read_text() == study_text(study), name  # as `python -m nlhinf.app.studies` writes it
        for key in PROFILE_KEYS:
            rows = study[key]
            assert type(rows) is type(small[key]), (name, key)
            if isinstance(rows, list) and rows and isinstance(rows[0], dict):
                assert all(r.keys() == {"axis", "level", "controller", "value"} for r in rows), (name, key)
        assert all(len(r) == 5 for r in study["missed"]) and all(len(r) == 6 for r in study["finished"])


def test_the_torque_limit_sentences_are_the_rm10_profiles():
    from nlhinf.app.prose import fragment_text

    bench = _committed()
    assert fragment_text("torque-saturation", bench) == (
        "at the model's limits no controller saturates; at 0.9 of them the command is clipped in at most 1.3 % of"
        " the periods and no peak error moves by more than 9 %; at 0.8 the waist and shoulder saturate in 2–9 % of"
        " the periods, the RNL PID's elbow in 2 %"
    )
    assert fragment_text("torque-fails", bench) == "at 0.7 every integral controller fails on every seed"
    assert fragment_text("torque-windup", bench) == (
        "the shoulder's peak |∫e dt| of the linear PID and NL PID grows from 0.18 / 0.16 rad s to 0.72 / 0.74 rad s"
        " at 0.7 (the shoulder saturated in 33–34 % of the periods) and their shoulder peak errors from 0.08–0.10"
        " to 0.41–0.42 rad"
    )
    assert fragment_text("torque-rnlpid", bench) == (
        "holds the smallest shoulder integral at 0.9 but fails most at 0.8 (3 of 4, the others at most 1 of 4),"
        " saturating most (7–9 % of the periods against 2–4 %)"
    )
    assert fragment_text("torque-nlpd", bench) == "its (large) peak errors move by at most 9 % down to 0.8"

    def edit(study):  # the NL PID holds every seed at 0.7; the RNL PID's shoulder winds up at 0.9
        _row(study, "failures", "torque_limit", 0.7, "nlpid")["value"][0] = 0
        _row(study, "median_peak_integral_error", "torque_limit", 0.9, "rnlpid")["value"][1] = 1.0
        _row(study, "median_peak_error", "torque_limit", 0.9, "pid")["value"][0] *= 1.5

    edited = _edited_study("rm10_rule-torque_limit", edit)
    assert fragment_text("torque-fails", edited) == "at 0.6 every integral controller fails on every seed"
    assert fragment_text("torque-rnlpid", edited).startswith("does not hold the shoulder integral at 0.9")
    assert "no peak error moves by more than 50 %" in fragment_text("torque-saturation", edited)


def test_the_exponent_sentence_is_the_per_joint_exponent_study():
    from nlhinf.app.prose import fragment_text

    assert fragment_text("exponent-runs", _committed()) == (
        "On the UR5 the NL PID's worst joint peaks at about 0.097 rad at p = ½ (shoulder lift), 0.12 at ¾ and 0.37"
        " at 1 (wrist 3, whose R grows 10-fold), while the shoulder lift's peak drops to 0.089; on the Z1 the NL"
        " PID's worst joint (joint 6) peaks at about 0.66 rad at p = ½, 0.93 at ¾ and 0.83 at 1. The linear PID"
        " orders the exponents the same on both arms"
    )

    def edit(study):  # the Z1's linear PID worst at p = 1, its NL PID's wrist 3 at p = 1 halved
        z1 = [r for r in study["rows"] if r["arm"] == "arm_z1"]
        z1[-1]["peak_error"]["linear PID"][5] = 5.0
        z1[-1]["peak_error"]["NL PID"][5] /= 2

    text = fragment_text("exponent-runs", _edited_study("per_joint_exponent", edit))
    assert "0.93 at ¾ and 0.41 at 1" in text and text.endswith("orders the exponents otherwise on arm_z1")


def test_the_exponent_studys_file_is_what_its_script_writes(tmp_path, monkeypatch):
    """benchmarks/per_joint_exponent.py --json, its compare runs replaced by the committed peaks: the w and R it
    computes today and the file's layout are the committed file's."""
    import importlib.util
    import sys

    from nlhinf.app.studies import load_studies

    spec = importlib.util.spec_from_file_location("pje", ROOT / "benchmarks" / "per_joint_exponent.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    committed = load_studies()["per_joint_exponent"]
    row = committed["rows"][0]
    monkeypatch.setattr(script, "peak_errors", lambda path, seeds: row["peak_error"])
    out = tmp_path / "e.json"
    argv = ["pje", row["arm"], "--p", f"{row['p']:g}", "--seeds", str(committed["seeds"]), "--json", str(out)]
    monkeypatch.setattr(sys, "argv", argv)
    script.main()
    assert json.loads(out.read_text()) == {"seeds": committed["seeds"], "rows": [row]}


def test_make_studies_reruns_each_studys_own_command_and_writes_its_file(tmp_path, monkeypatch):
    """``make studies`` (:func:`nlhinf.app.studies.rerun`): each study's command as :data:`STUDIES` states it,
    under this interpreter, from the checkout's root; a profile into its own folder (replaced), then its
    extract written to its committed file; the exponent study writes its own."""
    import sys

    from nlhinf.app import studies

    calls, written = [], {}
    monkeypatch.setattr(studies.subprocess, "run", lambda argv, check, cwd: calls.append((argv, check, cwd)))
    monkeypatch.setattr(studies, "profile_extract", lambda folder, command: {"folder": str(folder), "c": command})
    monkeypatch.setattr(studies, "atomic_write_text", lambda path, text: written.update({path: text}))
    paths = studies.rerun(tmp_path)
    assert paths == [studies.study_path(n) for n in studies.STUDIES]
    root = studies.SCENARIO_DIR.parent.parent
    for (argv, check, cwd), (name, (_, command)) in zip(calls, studies.STUDIES.items()):
        assert check and cwd == root and argv[0] == sys.executable
        own = command.split()[1:]
        if "robustness" in command:
            assert argv[1:] == [*own, "--out", str(tmp_path / name), "--overwrite"]
            assert json.loads(written[studies.study_path(name)])["folder"] == str(tmp_path / name)
        else:
            assert argv[1:] == own and studies.study_path(name) not in written


@pytest.mark.parametrize(
    ("r", "said"),
    [
        (float(np.nextafter(1.0, 0.0)), "lowers the error by 0 %"),
        (1.0, "leaves the error unchanged"),
        (1.5, "raises the error by 50 %"),
    ],
)
def test_a_ratio_of_one_reads_as_no_change(r, said):
    """prose._change's r < 1 / r > 1: a ratio one float below 1 lowers, exactly 1 leaves it, above raises."""
    from nlhinf.app.prose import _change

    assert _change(r, "the error") == said


@pytest.mark.parametrize(
    ("names", "said"), [(["pid"], "the linear PID"), (["nlpid", "pid"], "the linear PID and the NL PID")]
)
def test_one_controller_is_named_alone_and_two_joined_by_and(names, said):
    """prose._and's len(names) > 1: one controller is its name alone (no ' and ' before it), two are joined by
    'and', in the registry's order."""
    from nlhinf.app.prose import _and

    assert _and(names) == said


@pytest.mark.parametrize(("seeds", "said"), [([], ""), ([3], "3"), ([3, 5], "3 and 5"), ([1, 3, 5], "1, 3 and 5")])
def test_one_seed_is_named_alone_and_more_joined_by_and(seeds, said):
    """prose._seeds' len(seeds) > 1: one seed reads as itself, two or more end in 'and' (none: nothing)."""
    from nlhinf.app.prose import _seeds

    assert _seeds(seeds) == said
