"""The package's layers point one way: no module imports from a layer above its own.

    model   <- control <- design <- loop <- sweep <- analysis <- io/ui

Imports are read from the source (module level and inside functions), so a
lazy import does not hide an upward arrow. Two placements differ from the
issue's sketch, each for a reason: ``recording`` sits in the sweep layer (the
sweep writes the recordings it files in its journal), and ``plots`` in the
analysis layer (the report, which is analysis, draws them); ``regression``
reads and writes baseline files and loads scenarios by name, so it sits with
the io.
"""

import ast
from pathlib import Path

import nlhinf

LAYERS = {
    "model": ["data", "robots", "dynamics", "trajectories", "weights", "plant", "scenario"],
    "control": ["synthesis", "controllers", "stacked", "bounds"],
    "design": ["stability", "boundary_layer", "design"],
    "loop": ["sim", "batch", "metrics"],
    "sweep": ["journal", "executor", "recording", "bench", "speed", "converge"],
    "analysis": ["statistics", "compare", "plots", "report", "robustness"],
    "io": ["scenarios", "regression", "docs", "viewer", "cli", "__main__", "__init__"],
}
RANK = {m: i for i, (_, mods) in enumerate(LAYERS.items()) for m in mods}
PACKAGE = Path(nlhinf.__file__).parent


def _imports(path: Path) -> set[str]:
    """Package modules imported by ``path`` (relative ``from .x import`` and absolute ``nlhinf.x``)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level == 1 and node.module:
                out.add(node.module.split(".")[0])
            elif node.level == 1:
                out.update(a.name for a in node.names)
            elif node.module and node.module.startswith("nlhinf."):
                out.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            out.update(a.name.split(".")[1] for a in node.names if a.name.startswith("nlhinf."))
    return out - {"__version__"}


def test_every_module_has_a_layer():
    modules = {p.stem for p in PACKAGE.glob("*.py")}
    assert modules == set(RANK), f"unplaced: {modules - set(RANK)}, gone: {set(RANK) - modules}"


def test_no_module_imports_from_a_layer_above_it():
    upward = []
    for path in sorted(PACKAGE.glob("*.py")):
        me = path.stem
        for other in _imports(path):
            if other in RANK and RANK[other] > RANK[me]:
                upward.append(f"{me} ({_layer(me)}) imports {other} ({_layer(other)})")
    assert not upward, "\n".join(upward)


def _layer(module: str) -> str:
    return next(name for name, mods in LAYERS.items() if module in mods)


#: Issue 10: a function whose body (docstring aside) runs past this is split along its seams.
MAX_BODY_LINES = 60


def test_no_function_body_is_longer_than_sixty_lines():
    long = []
    for path in sorted(PACKAGE.glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                body = node.body
                if isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                    body = body[1:]  # the docstring
                if body and body[-1].end_lineno - body[0].lineno + 1 > MAX_BODY_LINES:
                    long.append(f"{path.stem}.{node.name}: {body[-1].end_lineno - body[0].lineno + 1} lines")
    assert not long, "\n".join(long)
