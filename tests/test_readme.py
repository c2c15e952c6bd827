"""The README's and docs/'s claims name the tests that back them: every test they name exists (a renamed test
breaks this); the README's verdict block is what the committed bench data gives."""

import ast
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _test_names() -> set[str]:
    names = set()
    for path in (ROOT / "tests").rglob("test_*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
                names.add(node.name)
    return names


def test_every_test_the_readme_and_docs_name_exists():
    text = "\n".join(p.read_text() for p in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))])
    named = set(re.findall(r"`(test_[a-z0-9_]+)`", text))
    # a name given as a prefix ("…_when_the_design_check_refuses") is matched by its end
    tails = set(re.findall(r"`…(_[a-z0-9_]+)`", text))
    have = _test_names()
    assert named, "the README and docs/ name no test"
    assert not named - have, sorted(named - have)
    assert all(any(t.endswith(tail) for t in have) for tail in tails), tails


def test_the_verdict_data_recomputes_the_verdict_table_it_was_written_from(tmp_path):
    from nlhinf.analysis.report import verdict_table
    from nlhinf.app.docs import verdict_data, verdicts_from_data

    from .analysis.test_report import EVEN, _hand_sweep

    sweep, nominal = _hand_sweep(EVEN), _hand_sweep([0.36])
    data = json.loads(json.dumps(verdict_data(sweep, nominal)))  # through JSON, as the file holds it
    assert verdicts_from_data(data) == verdict_table(sweep, nominal=nominal)
    assert "two_link" in data["sweep"] and len(data["sweep"]["two_link"]["runs"]) == 64


def test_docs_rewrites_only_the_block_between_the_markers(tmp_path, capsys, monkeypatch, bench_folder):
    import nlhinf.app.docs as docs
    from nlhinf.app.cli import main

    from .app.test_docs import _results_folder

    results = _results_folder(tmp_path, bench_folder)
    readme = tmp_path / "README.md"
    readme.write_text(f"# title\n\n{docs.BEGIN}\nstale table\n{docs.END}\n\nthe rest\n")
    monkeypatch.setattr(docs, "VERDICTS", tmp_path / "verdicts.json")
    monkeypatch.setattr(docs, "RESULTS", tmp_path / "results.json")
    argv = ["docs", str(results), "--readme", str(readme), "--docs", str(tmp_path / "no-pages")]
    assert main(argv) == 2  # no baseline.json: not a source checkout
    assert "is not one" in capsys.readouterr().err
    (tmp_path / "baseline.json").write_text("{}")
    assert main(argv) == 0
    text = readme.read_text()
    assert text.startswith("# title\n\n") and text.endswith("\n\nthe rest\n") and "stale table" not in text
    assert docs.readme_block(tmp_path / "verdicts.json") in text
    assert main(["docs", str(tmp_path / "nowhere"), "--readme", str(readme)]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_the_readmes_verdict_table_is_the_one_the_committed_bench_data_gives():
    """A hand edit of the table (or a change of the claims, the rule or the statistics) fails here until
    `python -m nlhinf docs results` is rerun after `make bench`."""
    from nlhinf.app.docs import VERDICTS, readme_block

    text = (ROOT / "README.md").read_text()
    assert readme_block(VERDICTS) in text


def test_the_readmes_method_text_names_the_rules_constants():
    """The constants the verdict method's prose types (the bootstrap's seed, the most seeds the power is
    searched to, the power target) are the code's and the claims file's (a typed copy drifts)."""
    from nlhinf.analysis.report import load_rule
    from nlhinf.analysis.statistics import BOOTSTRAP_SEED

    text, rule = (ROOT / "README.md").read_text(), load_rule()
    assert f"(PCG64's raw stream, seed {BOOTSTRAP_SEED})" in text
    assert f"stays at {rule.power_target:.0%} or more up to {rule.max_seeds} seeds".replace("%", " %") in text
