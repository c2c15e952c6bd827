"""Boundary flips: every ``<``, ``<=``, ``>``, ``>=`` of the package flipped at its edge, and a test that notices.

Issue 31, item 1: a search of the package for every ordering comparison in a rule and a test that would fail if
it flipped. Each operator of each :class:`ast.Compare` in ``nlhinf/**/*.py`` is one mutant (``<`` to ``<=``,
``<=`` to ``<``, ``>`` to ``>=``, ``>=`` to ``>``), named by its file, line, column and the comparison's text.
The mutant is applied to a fresh copy of the repository (the working tree is never edited) and only the tests
that execute its line run there (``-x -q -p no:cacheprovider``); it is *caught* when they fail, a *timeout*
(counted as caught, reported apart) when they run past ``--timeout``, a *survivor* when they pass, and
*uncovered* (a survivor) when no test executes the line.

Which tests execute a line comes from one run of the fast suite (``-m "not slow"``) under coverage with
per-test contexts (``--cov=nlhinf --cov-context=test``), cached in ``build/boundary_flips/`` under a key of the
package's content (``nlhinf/`` and the suite's helpers: every file of ``tests/`` but its ``test_*.py``), so a
rerun on the same commit is cheap; a test file that changed or is new is measured again on its own and merged.
Lines run only in a subprocess or in compiled (numba) code are not seen; a comparison in an ``@njit`` function
falls back to the tests of :data:`COMPILED`.

Each outcome names the first test that failed: a timing-sensitive test (``tests/sweep/test_bench_processes.py``)
that fails under load reads as a catch, so such a catch is worth a second run (delete its entry from
``build/boundary_flips/outcomes-KEY.json`` and ``--resume``).

A survivor listed in :data:`EQUIVALENT` (its file, the comparison's text, why no output a user reads can
change) is reported as *equivalent*; exit status 1 if any other survivor remains (or a run errs).

    python benchmarks/tools/boundary_flips.py                               # every mutant of the package
    python benchmarks/tools/boundary_flips.py --files nlhinf/analysis/report.py --json build/flips.json
    python benchmarks/tools/boundary_flips.py --resume                      # reuse the outcomes already recorded
    python benchmarks/tools/boundary_flips.py --list                        # the mutants, nothing run

``--resume`` reuses a recorded *caught* or *timeout* (the suite only grows) and a recorded survivor whose
covering tests and their files are unchanged; every other mutant runs again.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import hashlib
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # benchmarks/tools/ -> the checkout
CACHE = ROOT / "build" / "boundary_flips"
PYTEST = [sys.executable, "-m", "pytest", "-m", "not slow", "-p", "no:cacheprovider"]

#: the flip of each operator at its edge
FLIPS: dict[type[ast.cmpop], tuple[str, str]] = {
    ast.Lt: ("<", "<="),
    ast.LtE: ("<=", "<"),
    ast.Gt: (">", ">="),
    ast.GtE: (">=", ">"),
}

#: files whose comparisons inside ``@njit`` functions coverage cannot see: the tests that check them instead
COMPILED: dict[str, list[str]] = {
    "nlhinf/control/kernels.py": [
        "tests/loop/test_batch.py",
        "tests/control/test_controllers.py",
        "tests/design/test_plugin_layer.py",
    ],
}

#: (file, the comparison's source text, why flipping it changes nothing a user reads); where the text occurs in
#: more than one function, ``"function: text"`` names the one meant
EQUIVALENT: list[tuple[str, str, str]] = [
    (
        "nlhinf/analysis/report.py",
        "n < 2",
        "how many processes draw the figures (two figures in this process or in two): the same files either way",
    ),
    (
        "nlhinf/analysis/statistics.py",
        "min_seeds_for_level: 0.0 < level < 1.0",
        "a level of 0 or 1 let through is refused by order_statistic_rank, called at once, with the same"
        " ValueError and message (level must lie in (0, 1), got ...)",
    ),
    (
        "nlhinf/analysis/statistics.py",
        "n > 1",
        "at n = 1 both branches agree: order_statistic_rank's coverage 1 - 2 P(B <= 0) = 1 - 2 x 0.5 = 0.0, and"
        " false_pass_bound's (1 - 0.0) / 2 = 0.5",
    ),
    (
        "nlhinf/app/bench_scenario.py",
        "longest <= MOVE_TIME",
        "at longest == MOVE_TIME (1.5 s) the other branch gives ceil(15 - 1e-9) / 10 = 1.5 as well: the same move time",
    ),
    (
        "nlhinf/app/bench_scenario.py",
        "body < 0",
        "mj_name2id gives -1 or the id of the body named payload, never 0: id 0 is MuJoCo's world body, named"
        " world and not renamable (the worldbody takes no attributes)",
    ),
    (
        "nlhinf/control/controllers.py",
        "wn >= design.epsilon",
        "np.where(wn >= epsilon, wn, epsilon) is max(wn, epsilon): at wn == epsilon both branches are the same"
        " number, so the robust term's scale is the same",
    ),
    (
        "nlhinf/control/kernels.py",
        "wn >= eps",
        "wn if wn >= eps else eps is max(wn, eps): at wn == eps both branches are the same number",
    ),
    (
        "nlhinf/control/kernels.py",
        "rho > 0.0",
        "rho is T1[0, 0] where T1 = rho I, or the sentinel -1: a rho of 0 is T1 = 0, whose T1^-1 (np.linalg.inv,"
        " read in the constructor) raises first, so no controller runs with it",
    ),
    (
        "nlhinf/control/kernels.py",
        "abs(theta) > 1e150",
        "at |theta| = 1e150 both branches give t bit for bit: theta^2 + 1 rounds to 1e300, whose root is 1e150"
        " exactly, and 1 / (2e150) and 0.5 / 1e150 are the same correctly rounded quotient (the sign alike)",
    ),
    (
        "nlhinf/control/lyapunov.py",
        "len(_REDUCED_RHS) > 64",
        "when a memo of the right-hand sides is cleared (64 or 65 entries): an entry dropped is recomputed from"
        " the same Phi by the same arithmetic, the same numbers",
    ),
    (
        "nlhinf/control/lyapunov.py",
        "len(cache) > 64",
        "when a memo of the reduced system's work buffers is cleared (64 or 65 entries): an entry dropped is"
        " rebuilt with the same maps and shapes, the same numbers",
    ),
    (
        "nlhinf/control/synthesis.py",
        "w.gamma > 0",
        "R is positive definite by then (checked above), so sigma_max(R) > 0 and gamma = 0 fails"
        " gamma^2 > sigma_max with the same message either way",
    ),
    (
        "nlhinf/control/synthesis.py",
        "smin < -1e-9 * scale",
        "with integral weights the first disjunct (smin <= 1e-12 scale) already refuses smin = -1e-9 scale;"
        " without (Q3 = Q13 = Q23 = S3 = 0) T3 = 0 and X = 0 exactly, so the matrix is exactly 0 and smin = 0,"
        " never -1e-9 scale (scale >= 1)",
    ),
    (
        "nlhinf/design/boundary_layer.py",
        "layer_max[p] < 1.0",
        "growth = exp(log_growth_max) >= 1 (a Lindley recursion from 0, each step max(0, ...)), so at layer_max = 1"
        " the other condition, growth x layer_max < 1, fails already: the same verdict",
    ),
    (
        "nlhinf/design/boundary_layer.py",
        "width > 0",
        "a row whose bracket has width 0 is done at the first step (mid == lo == hi) and never moved (up and down"
        " are masked by done): its kappa, inf at >=, reaches only an x that is never taken",
    ),
    (
        "nlhinf/design/sanity.py",
        "g > hi[i]",
        "a finding at G = hi would need lo > G (its excess is above 0), and MuJoCo refuses a ctrlrange whose lower"
        " end is not below its upper one (the positive scale keeps the order): no finding reads the edge",
    ),
    (
        "nlhinf/loop/batch.py",
        "B * n <= 16",
        "which of two exact at-a-glance checks runs (Python's max and min on a list, or numpy's reductions): both"
        " pass the same states and torques, and a period either fails goes to the run-by-run check",
    ),
    (
        "nlhinf/loop/batch.py",
        "peak / np.abs(self.gear) < 0.5 * _MAXVAL",
        "at equality every control is at most half of mjMAXVAL, so the check this skips (a control above"
        " mjMAXVAL) could not find one: the same periods step in the rollout either way",
    ),
    (
        "nlhinf/loop/batch.py",
        "len(self.runs) > 1",
        "a batch of one steps in mujoco.rollout or on its own MjData: the same steps bit for bit (a run alone"
        " against the batch, test_batch's test_a_runs_numbers_do_not_depend_on_the_runs_it_is_batched_with)",
    ),
    (
        "nlhinf/loop/batch.py",
        "np.abs(u[alive]) > _MAXVAL",
        "a control of exactly mjMAXVAL is not bad to MuJoCo (mju_isBad: |x| > mjMAXVAL), and the period this"
        " sends plant by plant steps the same numbers as the rollout, bit for bit",
    ),
    (
        "nlhinf/model/trajectories.py",
        "Quintic.sample: np.asarray(t) > 0",
        "at t = 0 (s = 0) both derivatives are exactly 0 (30 s^2 - 60 s^3 + 30 s^4 and 60 s - 180 s^2 + 120"
        " s^3), so masking them changes no number",
    ),
    (
        "nlhinf/model/trajectories.py",
        "Quintic.sample: np.asarray(t) < T",
        "at t = T (s = 1) both derivatives are exactly 0 (30 - 60 + 30 and 60 - 180 + 120), so masking them"
        " changes no number",
    ),
    (
        "nlhinf/model/trajectories.py",
        "SmoothedTrapezoid.sample: t < 0",
        "at t = delay the first move starts from rest: s, ds and dds of tau = 0 are exactly 0 (sin 0 = 0,"
        " cos 0 = 1), the same as before the delay",
    ),
    (
        "nlhinf/model/trajectories.py",
        "SmoothedTrapezoid.sample: tp >= 0",
        "tp = 0 is a move's start, where s, ds and dds are exactly 0: the same level and zero rates as not rising",
    ),
    (
        "nlhinf/model/trajectories.py",
        "SmoothedTrapezoid.sample: tp < Tm + Th",
        "at tp = Tm + Th falling is true and the level and signs read falling before up, so up's end is never read",
    ),
    (
        "nlhinf/model/trajectories.py",
        "SmoothedTrapezoid.sample: tp < Tm",
        "at tp = Tm (a rise's end) rising at tau = 1 and holding give q = start + A and qd = 0 alike; only"
        " the sign of a zero qdd differs, which v = qdd_r - K x and every metric (|e|, e^2, |tau|) read as"
        " equal",
    ),
    (
        "nlhinf/model/trajectories.py",
        "SmoothedTrapezoid.sample: tp < 2 * Tm + Th",
        "at tp = 2 Tm + Th (a fall's end) falling at tau = 1 and resting give q = start and qd = 0 alike;"
        " only the sign of a zero qdd differs, which v = qdd_r - K x and every metric (|e|, e^2, |tau|) read"
        " as equal",
    ),
    *(
        (
            "nlhinf/loop/batch.py",
            source,
            "the batch loop's fast state check: a period it does not pass goes to _check_states, which ends a run"
            " only where |error| > max_error, so a state exactly at the limit takes the slow path and the same"
            " outcome (the test at the edge: tests/loop/test_batch.py's negative-error case)",
        )
        for source in ("max(e) <= max_error", "-min(e) <= max_error", "_max(np.abs(d, out=d), axis=None) <= max_error")
    ),
    *(
        (
            "nlhinf/loop/batch.py",
            source,
            "the batch loop's fast torque check: a period it does not pass goes to _check_torques, which ends a run"
            " only where |tau| > max_torque (not peak <= max_torque), so a command exactly at the limit takes the"
            " slow path and the same outcome",
        )
        for source in (
            "max(t) <= max_torque",
            "-min(t) <= max_torque",
            "_max(np.abs(tau, out=self._abs), axis=None) <= max_torque",
        )
    ),
]

OUTCOMES = ("caught", "timeout", "survivor", "equivalent", "uncovered", "error")


@dataclasses.dataclass(frozen=True)
class Mutant:
    """One operator of one comparison, flipped at its edge.

    Attributes
    ----------
    file : str
        The module, relative to the repository (``nlhinf/analysis/report.py``).
    line, col : int
        Where the operator stands (1-based line and character column).
    offset : int
        The operator's character offset in the file's text.
    op, flipped : str
        The operator and its flip.
    source : str
        The whole comparison's text, on one line.
    compiled : bool
        Whether it lies in an ``@njit`` function (coverage does not see its line).
    function : str
        The innermost function (or class) around it, dotted (``""`` at a module's top level).
    """

    file: str
    line: int
    col: int
    offset: int
    op: str
    flipped: str
    source: str
    compiled: bool = False
    function: str = ""

    @property
    def ident(self) -> str:
        """``file:line:col`` and the flip, unique in the package."""
        return f"{self.file}:{self.line}:{self.col} {self.op}->{self.flipped}"


def _char_offset(line_starts: list[int], lines: list[str], lineno: int, byte_col: int) -> int:
    """The character offset in the text of an AST position (its column counts UTF-8 bytes)."""
    line = lines[lineno - 1]
    return line_starts[lineno - 1] + len(line.encode()[:byte_col].decode())


def _scopes(tree: ast.Module) -> dict[int, str]:
    """The dotted name of the innermost function or class around each node (by ``id``)."""
    names: dict[int, str] = {}

    def visit(node: ast.AST, scope: str) -> None:
        """Name ``node``'s children with ``scope``, or their own name for a definition."""
        for child in ast.iter_child_nodes(node):
            inner = scope
            if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                inner = f"{scope}.{child.name}" if scope else child.name
            names[id(child)] = inner
            visit(child, inner)

    visit(tree, "")
    return names


def _njit_spans(tree: ast.Module) -> list[tuple[int, int]]:
    """The line spans of the functions decorated with ``njit`` (called or not)."""
    spans = []
    for node in ast.walk(tree):
        if isinstance(node, ast.FunctionDef):
            for dec in node.decorator_list:
                target = dec.func if isinstance(dec, ast.Call) else dec
                name = target.attr if isinstance(target, ast.Attribute) else getattr(target, "id", "")
                if name == "njit":
                    spans.append((node.lineno, node.end_lineno or node.lineno))
    return spans


def file_mutants(rel: str) -> list[Mutant]:
    """Every flippable operator of one module, in the order of the text."""
    text = (ROOT / rel).read_text()
    lines = text.splitlines(keepends=True)
    starts = [0]
    for line in lines:
        starts.append(starts[-1] + len(line))
    tree = ast.parse(text)
    spans, scopes = _njit_spans(tree), _scopes(tree)
    found = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Compare):
            continue
        source = " ".join((ast.get_source_segment(text, node) or "").split())
        operands = [node.left, *node.comparators]
        for i, op in enumerate(node.ops):
            if type(op) not in FLIPS:
                continue
            left, right = operands[i], operands[i + 1]
            lo = _char_offset(starts, lines, left.end_lineno, left.end_col_offset)
            hi = _char_offset(starts, lines, right.lineno, right.col_offset)
            gap = re.sub(r"#[^\n]*", lambda m: " " * len(m.group()), text[lo:hi])
            symbol, flipped = FLIPS[type(op)]
            match = re.search(r"<=|>=|<|>", gap)
            if match is None or match.group() != symbol:
                raise RuntimeError(f"{rel}:{left.end_lineno}: operator {symbol} not found between the operands")
            offset = lo + match.start()
            lineno = text.count("\n", 0, offset) + 1
            col = offset - starts[lineno - 1] + 1
            compiled = any(a <= lineno <= b for a, b in spans)
            found.append(Mutant(rel, lineno, col, offset, symbol, flipped, source, compiled, scopes[id(node)]))
    return sorted(found, key=lambda m: m.offset)


def package_files() -> list[str]:
    """Every module of the package, relative to the repository."""
    return sorted(str(p.relative_to(ROOT)) for p in (ROOT / "nlhinf").rglob("*.py"))


def _digest(paths: list[Path]) -> str:
    """A short hash of these files' names (relative to the repository) and contents."""
    h = hashlib.sha256()
    for path in sorted(paths):
        h.update(str(path.relative_to(ROOT)).encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]


def package_key() -> str:
    """The cache key: the package's content and the suite's helpers (every tests/ file but its test_*.py)."""
    helpers = [p for p in (ROOT / "tests").rglob("*") if p.is_file() and not _is_test_file(p)]
    helpers = [p for p in helpers if "__pycache__" not in p.parts]
    return _digest([ROOT / f for f in package_files()] + helpers)


def _is_test_file(path: Path) -> bool:
    """Whether ``path`` is one of the suite's test files (``tests/test_*.py``, ``tests/LAYER/test_*.py``)."""
    return ROOT / "tests" in path.parents and path.name.startswith("test_") and path.suffix == ".py"


def test_file_hashes() -> dict[str, str]:
    """Each test file of the suite and the hash of its content."""
    return {str(p.relative_to(ROOT)): _digest([p]) for p in sorted((ROOT / "tests").rglob("test_*.py"))}


def _junit_key(nodeid: str) -> str:
    """A node id as the JUnit report names it (``tests.test_a.Class::test_b[p]``)."""
    file, *classes, name = nodeid.split("::")
    return ".".join([file[:-3].replace("/", "."), *classes]) + "::" + name


def read_measurement(data_file: Path, junit: Path) -> dict:
    """The lines each test executed (coverage contexts), each test's seconds and the tests that failed."""
    import coverage

    data = coverage.CoverageData(basename=str(data_file))
    data.read()
    lines: dict[str, dict[str, set[str]]] = defaultdict(lambda: defaultdict(set))
    for measured in data.measured_files():
        rel = str(Path(measured).resolve().relative_to(ROOT.resolve()))
        for lineno, contexts in data.contexts_by_lineno(measured).items():
            for context in contexts:
                if context:
                    lines[rel][str(lineno)].add(context.rsplit("|", 1)[0])
    seconds, failed = {}, []
    for case in ET.parse(junit).getroot().iter("testcase"):
        key = f"{case.get('classname')}::{case.get('name')}"
        seconds[key] = seconds.get(key, 0.0) + float(case.get("time") or 0.0)
        if case.find("failure") is not None or case.find("error") is not None:
            failed.append(key)
    tests = sorted({t for by_line in lines.values() for ts in by_line.values() for t in ts})
    durations = {t: seconds.get(_junit_key(t), 60.0) for t in tests}
    failing = sorted(t for t in tests if _junit_key(t) in set(failed))
    as_lists = {f: {n: sorted(ts) for n, ts in by_line.items()} for f, by_line in lines.items()}
    return {"lines": as_lists, "durations": durations, "failing": failing}


def measure(test_files: list[str] | None) -> dict:
    """Run the fast suite (or some of its files) under coverage with per-test contexts; read what it measured."""
    CACHE.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=CACHE, prefix="measure-") as tmp:
        data_file, junit = Path(tmp) / "coverage.sqlite", Path(tmp) / "junit.xml"
        command = [*PYTEST, "-q", "--cov=nlhinf", "--cov-context=test", "--cov-report=", f"--junitxml={junit}"]
        env = {**os.environ, "COVERAGE_FILE": str(data_file), "PYTHONPATH": str(ROOT)}
        print(f"measuring coverage: {' '.join(test_files or ['the fast suite'])}", file=sys.stderr, flush=True)
        subprocess.run([*command, *(test_files or [])], cwd=ROOT, env=env, stdout=subprocess.DEVNULL, check=False)
        return read_measurement(data_file, junit)


def _merge(into: dict, part: dict, replaced: set[str]) -> None:
    """Drop the tests of the replaced files from ``into``, then add ``part``'s."""

    def keep(test: str) -> bool:
        """Whether the test's file is not one measured again."""
        return test.split("::", 1)[0] not in replaced

    for by_line in into["lines"].values():
        for lineno in list(by_line):
            by_line[lineno] = [t for t in by_line[lineno] if keep(t)]
    into["durations"] = {t: s for t, s in into["durations"].items() if keep(t)}
    into["failing"] = [t for t in into["failing"] if keep(t)]
    for file, by_line in part["lines"].items():
        target = into["lines"].setdefault(file, {})
        for lineno, tests in by_line.items():
            target[lineno] = sorted(set(target.get(lineno, [])) | set(tests))
    into["durations"].update(part["durations"])
    into["failing"] = sorted(set(into["failing"]) | set(part["failing"]))


def coverage_map(refresh: bool = False) -> dict:
    """The cached map of lines to tests for this package; test files changed since are measured and merged."""
    key = package_key()
    path = CACHE / f"coverage-{key}.json"
    hashes = test_file_hashes()
    if path.exists() and not refresh:
        cov = json.loads(path.read_text())
        stale = {f for f, h in hashes.items() if cov["test_files"].get(f) != h} | (set(cov["test_files"]) - set(hashes))
        if stale:
            _merge(cov, measure(sorted(stale & set(hashes))) if stale & set(hashes) else _empty(), stale)
    else:
        cov = measure(None)
    cov["key"], cov["test_files"] = key, hashes
    CACHE.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(cov, indent=0, sort_keys=True))
    return cov


def _empty() -> dict:
    """A measurement of no test."""
    return {"lines": {}, "durations": {}, "failing": []}


def covering_tests(cov: dict, mutant: Mutant) -> list[str]:
    """The tests that execute the mutant's line: the module's own test file first (``test_NAME.py`` or
    ``test_NAMEs.py``, in its layer's folder of ``tests/`` or any other), then the quickest file first;
    a whole file where all its tests do."""
    if mutant.compiled and mutant.file in COMPILED:
        return list(COMPILED[mutant.file])
    failing = set(cov["failing"])
    tests = [t for t in cov["lines"].get(mutant.file, {}).get(str(mutant.line), []) if t not in failing]
    by_file: dict[str, list[str]] = defaultdict(list)
    for test in tests:
        by_file[test.split("::", 1)[0]].append(test)
    all_of: Counter[str] = Counter(t.split("::", 1)[0] for t in cov["durations"])
    stem = Path(mutant.file).stem
    mirror = {f"test_{stem}.py", f"test_{stem}s.py"}  # by name: tests/sweep/test_bench.py for nlhinf/sweep/bench.py
    order = sorted(
        by_file, key=lambda f: (Path(f).name not in mirror, sum(cov["durations"].get(t, 60.0) for t in by_file[f]), f)
    )
    chosen = []
    for file in order:
        if len(by_file[file]) == all_of[file] and not failing & {t for t in cov["durations"] if t.startswith(file)}:
            chosen.append(file)
        else:
            chosen.extend(sorted(by_file[file], key=lambda t: cov["durations"].get(t, 60.0)))
    return chosen


def tests_digest(cov: dict, tests: list[str]) -> str:
    """What a survivor's outcome depends on: its covering tests and their files' content."""
    files = sorted({t.split("::", 1)[0] for t in tests})
    text = json.dumps([tests, [cov["test_files"].get(f, "") for f in files]])
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def snapshot(dest: Path) -> None:
    """The repository's files (tracked and untracked, not ignored) and numba's caches into ``dest``, once per
    invocation: every mutant starts from this copy, so an edit made while the tool runs never reaches one."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT, capture_output=True
    ).stdout.decode()
    cached = [str(p.relative_to(ROOT)) for p in (ROOT / "nlhinf").rglob("__pycache__/*.nb[ic]")]
    for rel in [*filter(None, listed.split("\0")), *cached]:
        source = ROOT / rel
        if source.is_file():
            (dest / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, dest / rel)


def copy_repository(source: Path, dest: Path, mutated: str) -> None:
    """The snapshot ``source`` into ``dest``, without numba's caches of the mutated module (a compiled function
    is reused only where its source is unchanged; the copies keep the modification times numba checks)."""
    stem = Path(mutated).stem

    def skip(folder: str, names: list[str]) -> list[str]:
        """The mutated module's numba caches."""
        if Path(folder) != source / Path(mutated).parent / "__pycache__":
            return []
        return [n for n in names if n.startswith(stem + ".") and n.endswith((".nbi", ".nbc"))]

    shutil.copytree(source, dest, ignore=skip, dirs_exist_ok=True)


def _summary_line(stdout: str) -> str:
    """The first failing test and pytest's last line."""
    lines = stdout.strip().splitlines()
    failed = next((ln.split(" - ")[0] for ln in lines if ln.startswith(("FAILED ", "ERROR "))), "")
    return " ".join(filter(None, [failed, lines[-1] if lines else ""]))[:300]


def run_mutant(mutant: Mutant, tests: list[str], timeout: float, source: Path) -> dict:
    """Apply the flip to a copy of the snapshot ``source``, run the tests there, and say what happened."""
    t0 = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="nlhinf-flip-") as tmp:
        root = Path(tmp)
        copy_repository(source, root, mutant.file)
        path = root / mutant.file
        text = path.read_text()
        assert text[mutant.offset : mutant.offset + len(mutant.op)] == mutant.op, mutant.ident
        end = mutant.offset + len(mutant.op)
        path.write_text(text[: mutant.offset] + mutant.flipped + text[end:])
        env = {**os.environ, "PYTHONPATH": str(root)}
        proc = subprocess.Popen(
            [*PYTEST, "-x", "-q", *tests],
            cwd=root,
            env=env,
            text=True,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        try:
            stdout, _ = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            return {"outcome": "timeout", "seconds": time.monotonic() - t0, "detail": f"past {timeout:.0f} s"}
    rc = proc.returncode
    outcome = {0: "survivor", 1: "caught", 2: "caught"}.get(rc, "error")
    detail = _summary_line(stdout) if rc != 2 else "collection or import failed: " + _summary_line(stdout)
    return {"outcome": outcome, "seconds": time.monotonic() - t0, "detail": detail}


def equivalence(mutant: Mutant) -> str | None:
    """The reason :data:`EQUIVALENT` gives for this comparison, if it lists it."""
    for file, source, reason in EQUIVALENT:
        if file == mutant.file and source in (mutant.source, f"{mutant.function}: {mutant.source}"):
            return reason
    return None


def folder(file: str) -> str:
    """The package folder a module belongs to (``nlhinf/analysis``; ``nlhinf`` for the top level)."""
    return str(Path(file).parent)


def markdown(rows: list[dict]) -> str:
    """The outcomes: counts per folder, then one row per mutant."""
    counts: dict[str, Counter[str]] = defaultdict(Counter)
    for row in rows:
        counts[folder(row["file"])][row["outcome"]] += 1
    out = ["| folder | " + " | ".join(OUTCOMES) + " | total |", "|---|" + "---:|" * (len(OUTCOMES) + 1)]
    total: Counter[str] = Counter()
    for name in sorted(counts):
        total.update(counts[name])
        cells = " | ".join(str(counts[name][o]) for o in OUTCOMES)
        out.append(f"| {name} | {cells} | {sum(counts[name].values())} |")
    out.append("| **all** | " + " | ".join(str(total[o]) for o in OUTCOMES) + f" | {sum(total.values())} |")
    out += ["", "| mutant | comparison | outcome | tests | s | detail |", "|---|---|---|---:|---:|---|"]
    for row in rows:
        detail = row.get("reason") or row.get("detail", "")
        source = row["source"].replace("|", "\\|")
        out.append(
            f"| `{row['ident']}` | `{source}` | {row['outcome']} | {row['tests']} | {row['seconds']:.0f} | "
            f"{detail.replace('|', '/')} |"
        )
    return "\n".join(out)


def evaluate(mutant: Mutant, cov: dict, state: dict, args: argparse.Namespace) -> dict:
    """One mutant's outcome: recorded (``--resume``), uncovered, or run now."""
    tests = covering_tests(cov, mutant)
    digest = tests_digest(cov, tests)
    recorded = state.get(mutant.ident) if args.resume else None
    if recorded and (recorded["outcome"] in ("caught", "timeout") or recorded.get("digest") == digest):
        result = {**recorded, "recorded": True}
    elif not tests:
        result = {"outcome": "uncovered", "seconds": 0.0, "detail": "no test executes the line"}
    else:
        result = run_mutant(mutant, tests, args.timeout, args.snapshot)
    result["digest"], result["tests"] = digest, len(tests)
    state[mutant.ident] = {k: v for k, v in result.items() if k != "recorded"}
    return result


def parse_args(argv: list[str]) -> argparse.Namespace:
    """The command line."""
    parser = argparse.ArgumentParser(prog="benchmarks/tools/boundary_flips.py", description=__doc__.split("\n\n")[0])
    parser.add_argument("--files", nargs="+", metavar="PATH", help="modules to mutate (all of nlhinf/)")
    parser.add_argument("--json", type=Path, metavar="PATH", help="write the outcomes as JSON here")
    parser.add_argument("--resume", action="store_true", help="reuse the outcomes recorded for this package")
    parser.add_argument("--timeout", type=float, default=300.0, help="seconds per mutant (300)")
    parser.add_argument("--refresh-coverage", action="store_true", help="measure the whole suite again")
    parser.add_argument("--list", action="store_true", help="list the mutants and their tests; run nothing")
    parser.add_argument("--only", nargs="+", metavar="FILE:LINE", help="only the mutants at these lines")
    return parser.parse_args(argv)


def select(args: argparse.Namespace) -> list[Mutant]:
    """The mutants the command line asks for."""
    files = [str(Path(f)) for f in args.files] if args.files else package_files()
    mutants = [m for f in files for m in file_mutants(f)]
    if args.only:
        wanted = set(args.only)
        mutants = [m for m in mutants if f"{m.file}:{m.line}" in wanted or f"{m.file}:{m.line}:{m.col}" in wanted]
    return mutants


def run_all(mutants: list[Mutant], cov: dict, args: argparse.Namespace) -> list[dict]:
    """Each mutant's outcome, recorded as it comes (``--resume`` reads the record), and printed to stderr."""
    state_path = CACHE / f"outcomes-{cov['key']}.json"
    state = json.loads(state_path.read_text()) if state_path.exists() else {}
    rows = []
    for i, mutant in enumerate(mutants, 1):
        result = evaluate(mutant, cov, state, args)
        state_path.write_text(json.dumps(state, indent=1, sort_keys=True))
        reason = equivalence(mutant) if result["outcome"] in ("survivor", "uncovered") else None
        row = {**dataclasses.asdict(mutant), "ident": mutant.ident, **result}
        if reason:
            row.update(outcome="equivalent", reason=reason, was=result["outcome"])
        rows.append(row)
        was = " (recorded)" if row.get("recorded") else ""
        print(
            f"[{i}/{len(mutants)}] {row['outcome']:10s} {row['seconds']:6.1f} s{was}  {mutant.ident}  {mutant.source}"
            f"  {row.get('detail', '')[:120]}",
            file=sys.stderr,
            flush=True,
        )
    return rows


def main(argv: list[str]) -> int:
    """Flip every selected comparison, run its tests, print the table; 1 if an unlisted survivor remains."""
    args = parse_args(argv)
    mutants = select(args)
    cov = coverage_map(args.refresh_coverage)
    if args.list:
        for m in mutants:
            print(f"{m.ident}  {m.source}  [{len(covering_tests(cov, m))} tests]")
        return 0
    with tempfile.TemporaryDirectory(prefix="nlhinf-flips-snapshot-") as tmp:
        args.snapshot = Path(tmp)
        snapshot(args.snapshot)
        rows = run_all(mutants, cov, args)
    print(markdown(rows))
    listed = {(f, s) for f, s, _ in EQUIVALENT}
    stale = listed - {(m.file, s) for m in mutants for s in (m.source, f"{m.function}: {m.source}")}
    if stale and not args.files and not args.only:
        print(f"EQUIVALENT entries that match no comparison: {sorted(stale)}", file=sys.stderr)
    if args.json:
        args.json.write_text(
            json.dumps({"key": cov["key"], "failing_baseline": cov["failing"], "mutants": rows}, indent=1)
        )
    return 1 if any(r["outcome"] in ("survivor", "uncovered", "error") for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
