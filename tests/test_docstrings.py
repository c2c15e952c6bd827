"""Module docstrings are short (issue 21): about 15 lines, what the module is for, the detail in docs/."""

import ast
from pathlib import Path

import nlhinf

PACKAGE = Path(nlhinf.__file__).parent
#: "About 15 lines": a few lines of slack, and no more; what does not fit goes to a page of docs/.
MAX_LINES = 18


def module_docstring_lines(path: Path) -> int:
    """Lines of a module's docstring as ``help`` shows it (indentation and blank ends removed); 0 if none."""
    doc = ast.get_docstring(ast.parse(path.read_text()))
    return len(doc.splitlines()) if doc else 0


def test_the_count_is_of_the_docstring_alone(tmp_path):
    module = tmp_path / "m.py"
    module.write_text('"""One.\n\n    Three, indented.\n"""\n\nX = """not a docstring\n\n\n"""\n')
    assert module_docstring_lines(module) == 3
    module.write_text("X = 1\n")
    assert module_docstring_lines(module) == 0


def test_every_module_docstring_is_at_most_eighteen_lines():
    long = {
        str(p.relative_to(PACKAGE.parent)): n
        for p in sorted(PACKAGE.rglob("*.py"))
        if "_mjcf" not in p.parts and (n := module_docstring_lines(p)) > MAX_LINES
    }
    assert not long, f"module docstrings over {MAX_LINES} lines (move the detail to docs/): {long}"
