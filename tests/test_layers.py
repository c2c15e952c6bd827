"""The package's layers are its folders, and every import points down.

    model <- control <- design <- loop <- sweep <- analysis <- app

The order is :data:`nlhinf.LAYERS`; each folder's docstring says what it may
import. Imports are read from the source (module level and inside functions),
so a lazy import does not hide an upward arrow. ``nlhinf/errors.py``,
``nlhinf/_version.py``, ``nlhinf/atomic.py``, ``nlhinf/codec.py``, ``nlhinf/interrupt.py`` and
``nlhinf/table.py`` sit below every layer and import nothing of the package. The suite mirrors the layers
(``tests/LAYER/``).
"""

import ast
import functools
from pathlib import Path

import nlhinf

PACKAGE = Path(nlhinf.__file__).parent
#: Modules beneath every layer, at the package's top.
BASE = {"errors", "_version", "atomic", "codec", "interrupt", "table"}
#: Modules kept only as deprecated aliases of a renamed layer (``nlhinf.io`` is ``nlhinf.app``, issue 32).
DEPRECATED = {"io"}
RANK = {**{m: -1 for m in BASE}, **{layer: i for i, layer in enumerate(nlhinf.LAYERS)}}


@functools.cache
def _tree(path: Path) -> ast.Module:
    """``path`` parsed once for the whole file (the tests below walk every module four times; none edits it)."""
    return ast.parse(path.read_text())


def _modules() -> list[Path]:
    return sorted(p for p in PACKAGE.rglob("*.py") if "_mjcf" not in p.parts)


def _dotted(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Dotted names of the package's modules (or subpackages) that ``path`` imports."""
    me = _dotted(path).split(".")
    package = me if path.name == "__init__.py" else me[:-1]
    out = set()
    for node in ast.walk(_tree(path)):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
                out.update([module] if node.module else [f"{module}.{a.name}" for a in node.names])
            elif node.module and node.module.startswith("nlhinf"):
                out.add(node.module)
        elif isinstance(node, ast.Import):
            out.update(a.name for a in node.names if a.name.startswith("nlhinf"))
    return out


def _layer(dotted: str) -> str | None:
    """The layer (or base module) a dotted name lies in; None for the package itself."""
    parts = dotted.split(".")
    return parts[1] if len(parts) > 1 else None


def test_the_package_is_its_layer_folders_and_the_base_modules():
    top = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__", "__main__"}
    folders = {p.name for p in PACKAGE.iterdir() if (p / "__init__.py").is_file()}
    assert top == BASE | DEPRECATED, f"modules outside a layer folder: {top - BASE - DEPRECATED}"
    assert folders == set(nlhinf.LAYERS), f"folders {folders} != layers {nlhinf.LAYERS}"
    for layer in nlhinf.LAYERS:
        doc = ast.get_docstring(ast.parse((PACKAGE / layer / "__init__.py").read_text()))
        assert doc and "import" in doc, f"nlhinf/{layer}/__init__.py does not say what it may import"


def test_the_old_name_of_the_application_layer_warns_and_gives_its_modules_themselves():
    """``nlhinf.io`` was renamed ``nlhinf.app``: a script of the old name still runs, told to move, and what it
    imports is the one module (its functions and state), not a second copy of it."""
    import importlib.util
    import subprocess
    import sys

    code = (
        "import warnings; warnings.simplefilter('error', DeprecationWarning)\n"
        "try:\n import nlhinf.io.scenario_files\nexcept DeprecationWarning as w: print(w)\n"
        "warnings.simplefilter('ignore')\n"
        "import nlhinf.io.scenario_files as old, nlhinf.app.scenario_files as new\n"
        "from nlhinf.io.cli import main\n"
        "import nlhinf.app.cli\n"
        "print(old is new, new.__spec__.name, main is nlhinf.app.cli.main)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.splitlines() == ["nlhinf.io is deprecated: it is now nlhinf.app", "True nlhinf.app.scenario_files True"]
    assert importlib.util.find_spec("nlhinf.app.cli") is not None


def test_no_module_imports_from_a_layer_above_it():
    upward = []
    for path in _modules():
        me = _layer(_dotted(path))
        if me is None or me == "__main__":
            continue  # the package's __init__ re-exports the API and __main__ starts the CLI
        for other in _imports(path):
            there = _layer(other)
            if there is not None and RANK[there] > RANK[me]:
                upward.append(f"{_dotted(path)} ({me}) imports {other} ({there})")
    assert not upward, "\n".join(upward)


def test_the_base_modules_import_nothing_of_the_package():
    for name in BASE:
        assert not _imports(PACKAGE / f"{name}.py"), name


def test_no_module_imports_a_private_name_of_another():
    private = []
    for path in _modules():
        for node in ast.walk(_tree(path)):
            if isinstance(node, ast.ImportFrom) and (node.level or (node.module or "").startswith("nlhinf")):
                private += [
                    f"{_dotted(path)}: {node.module}.{a.name}"
                    for a in node.names
                    if a.name.startswith("_") and a.name != "__version__"
                ]
    assert not private, "\n".join(private)


def test_every_name_a_module_exports_is_defined_there():
    """One definition site per name: only ``nlhinf/__init__.py`` re-exports."""
    foreign = []
    for path in _modules():
        if path.name == "__init__.py":
            continue
        tree = _tree(path)
        exported = next(
            (
                ast.literal_eval(n.value)
                for n in tree.body
                if isinstance(n, ast.Assign) and any(getattr(t, "id", "") == "__all__" for t in n.targets)
            ),
            [],
        )
        imports = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))]
        imported = {a.asname or a.name for n in imports for a in n.names}
        foreign += [f"{_dotted(path)}.{name}" for name in exported if name in imported]
    assert not foreign, "re-exported from a module that does not define them:\n" + "\n".join(foreign)


#: Issue 10: a function whose body (docstring aside) runs past this is split along its seams.
MAX_BODY_LINES = 60


def test_no_function_body_is_longer_than_sixty_lines():
    long = []
    for path in _modules():
        for node in ast.walk(_tree(path)):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                body = node.body
                if isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                    body = body[1:]  # the docstring
                if body and body[-1].end_lineno - body[0].lineno + 1 > MAX_BODY_LINES:
                    long.append(f"{_dotted(path)}.{node.name}: {body[-1].end_lineno - body[0].lineno + 1} lines")
    assert not long, "\n".join(long)


def _import_graph() -> dict[str, set[str]]:
    """Each module's imports of the package's other modules (a package's ``__init__`` left out: it re-exports
    what its modules define, and a module reaching a sibling through it is read as reaching the sibling)."""
    modules = {_dotted(p): p for p in _modules() if p.name != "__init__.py"}
    graph = {}
    for name, path in modules.items():
        graph[name] = {m for m in _imports(path) if m in modules and m != name}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One import cycle of ``graph`` as its modules in order, or None (a depth-first search)."""
    state: dict[str, int] = {}  # 1 on the path, 2 done
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        path.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        path.pop()
        state[node] = 2
        return None

    for start in sorted(graph):
        if start not in state and (found := visit(start)):
            return found
    return None


def test_no_two_modules_import_each_other_round_a_circle():
    """Within a layer too (issue 32): a circle of imports, module level or inside a function, is a pair of
    topics that cannot be read, tested or changed apart."""
    cycle = _cycle(_import_graph())
    assert cycle is None, " -> ".join(cycle)


def test_the_circle_search_finds_a_circle_and_passes_a_chain():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) is None


def test_every_markdown_table_is_written_by_the_one_table_type():
    """Issue 32, tables as data: a table is a :class:`nlhinf.table.Table`, rendered in one place; a module that
    writes a table's rule line itself builds a table the docs could only read back by parsing it."""
    writers = [
        _dotted(path)
        for path in _modules()
        if path.name != "table.py" and ("|---" in path.read_text() or "|:--" in path.read_text())
    ]
    assert not writers, writers


TESTS = Path(__file__).parent


def _tests_of(path: Path) -> set[str]:
    """The layers a test module imports from (``nlhinf.LAYER...``) or its docstring names as its subject
    (``nlhinf/LAYER/...``: a module that runs its code in a process of its own), and ``"sibling"`` for a test
    module of its own folder (a relative import: the processes' tests drive the sweep through the bench tests')."""
    tree = ast.parse(path.read_text())
    found = {m for m in nlhinf.LAYERS if f"nlhinf/{m}/" in (ast.get_docstring(tree) or "").split(":")[0]}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level == 1:
            found.add("sibling")
        names = [node.module or ""] if isinstance(node, ast.ImportFrom) else []
        names += [a.name for a in node.names] if isinstance(node, ast.Import) else []
        if isinstance(node, ast.ImportFrom) and node.module == "nlhinf":
            names += [f"nlhinf.{a.name}" for a in node.names]
        found.update(n.split(".")[1] for n in names if n.startswith("nlhinf.") and n.count(".") >= 1)
    return found


def test_the_suite_mirrors_the_layers():
    """Issue 32: ``tests/LAYER/`` for every layer and no other folder (beside the oracle ``reference/``), each a
    package; a test module there imports from its layer (or a test module beside it)."""
    folders = {p.name for p in TESTS.iterdir() if p.is_dir() and p.name != "__pycache__"}
    assert folders == set(nlhinf.LAYERS) | {"reference"}
    assert all((TESTS / f / "__init__.py").is_file() for f in folders)
    strays = [
        f"{path.relative_to(TESTS)} imports from {sorted(_tests_of(path)) or 'no layer'}"
        for layer in nlhinf.LAYERS
        for path in sorted((TESTS / layer).glob("test_*.py"))
        if not _tests_of(path) & {layer, "sibling"}
    ]
    assert not strays, strays


def test_the_mirror_rule_reads_an_import_of_the_layer_and_a_sibling(tmp_path):
    cases = {
        "import nlhinf.loop.sim": {"loop"},
        "from nlhinf.sweep.bench import run_sweep": {"sweep"},
        "from nlhinf import model": {"model"},
        "from .test_bench import x": {"sibling"},
        "import numpy": set(),
        '"""nlhinf/app/warm.py: what make venv compiles."""': {"app"},
        '"""The kernels\' cache: see nlhinf/app/warm.py."""': set(),  # named, not the subject
    }
    for i, (source, layers) in enumerate(cases.items()):
        path = tmp_path / f"t{i}.py"
        path.write_text(source + "\n")
        assert _tests_of(path) == layers, source
