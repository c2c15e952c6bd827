"""The README's claims name the tests that back them: every test it names exists (a renamed test breaks this)."""

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _test_names() -> set[str]:
    names = set()
    for path in (ROOT / "tests").glob("test_*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.FunctionDef) and node.name.startswith("test_"):
                names.add(node.name)
    return names


def test_every_test_the_readme_names_exists():
    text = (ROOT / "README.md").read_text()
    named = set(re.findall(r"`(test_[a-z0-9_]+)`", text))
    # a name given as a prefix ("…_when_the_design_check_refuses") is matched by its end
    tails = set(re.findall(r"`…(_[a-z0-9_]+)`", text))
    have = _test_names()
    assert named, "the README names no test"
    assert not named - have, sorted(named - have)
    assert all(any(t.endswith(tail) for t in have) for tail in tails), tails
