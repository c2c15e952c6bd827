"""Generated blocks of the README and docs/: every table of results is recomputed from committed bench data.

``bench`` writes ``verdicts.json`` beside its report (:func:`write_verdicts`):
the status and per-joint peak errors of every run the verdict table reads.
``python -m nlhinf docs RESULTS`` checks that RESULTS is a complete bench of
this code (:mod:`nlhinf.app.bench_check`), then replaces as one set
``benchmarks/data/verdicts.json`` (a copy), ``benchmarks/data/results.json`` (what the
docs read of ``summary.json`` and the profiles, :func:`results_data`) and
every generated block: the README's verdict table between :data:`BEGIN` and
:data:`END`, and in ``docs/*.md`` each block between
``<!-- generated: KIND ARG ... -->`` and ``<!-- end of generated: KIND ARG -->``
(:data:`BLOCKS` lists the kinds), and each sentence's fragment between
``<!-- generated: fig NAME -->`` and its end (:mod:`nlhinf.app.prose`). ``tests/test_readme.py`` and
``tests/app/test_docs.py`` recompute every block from the committed files, so a
hand edit of a table fails the suite until the command is rerun. The
``performance KIND`` blocks read :data:`PERFORMANCE`, which
``benchmarks/performance.py`` writes; :mod:`nlhinf.analysis.performance` judges its
targets and renders each block (its command, machine and date, the target it is held against).
"""

from __future__ import annotations

import dataclasses
import functools
import json
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np

from ..analysis.claims import claimed_scenarios
from ..analysis.compare import from_sweep, metric_table, ratio_table
from ..analysis.performance import performance_block
from ..analysis.robustness import ProfileResult
from ..analysis.robustness import summary_table as robustness_table
from ..analysis.tables import ablation, ablation_groups, arms_table, summary_table, verdict_table
from ..atomic import atomic_write_text, replace_all
from ..codec import from_plain, strict_json
from ..design.stability import Prediction
from ..errors import ResultsFolderError
from ..loop.metrics import RunMetrics
from ..model.data import BENCH_DATA_DIR, SCENARIO_DIR
from ..model.scenario import Scenario
from ..sweep.bench import Sweep
from ..sweep.journal import RunResult
from ..table import Table
from .bench_check import bench_profiles, environment_note, verify_bench, version_note
from .prose import FRAGMENTS, fragment_text
from .scenario_files import load_scenario
from .studies import load_studies

__all__ = [
    "BEGIN",
    "BLOCKS",
    "END",
    "Bench",
    "PERFORMANCE",
    "RESULTS",
    "block",
    "blocks_in",
    "blocks_text",
    "fragment",
    "fragments_in",
    "readme_block",
    "readme_text",
    "regenerate",
    "results_data",
    "update_blocks",
    "update_readme",
    "verdict_data",
    "verdicts_from_data",
    "write_verdicts",
]

#: The README's verdict block: a generated block of kind ``verdicts``, the one marker syntax of every page.
BEGIN = "<!-- generated: verdicts; by `python -m nlhinf docs results` from benchmarks/data/verdicts.json -->"
END = "<!-- end of generated: verdicts -->"
#: Where the committed copy of the last bench's verdict data lives (development data, like the baseline).
VERDICTS = BENCH_DATA_DIR / "verdicts.json"
#: Where the committed extract of the last bench's summary and robustness profiles lives.
RESULTS = BENCH_DATA_DIR / "results.json"
#: The metrics the docs' tables read of each run (the rest of summary.json stays out of the repository).
DOC_METRICS = ("peak_error", "steady_state_error", "peak_torque", "torque_variation")
#: A generated block of docs/: ``<!-- generated: KIND ARG; ... -->`` ... ``<!-- end of generated: KIND ARG -->``.
_BLOCK = re.compile(
    r"<!-- generated: (?P<key>[a-z_]+(?: [A-Za-z0-9_-]+)?);[^\n]*-->\n.*?<!-- end of generated: (?P=key) -->", re.S
)
#: A generated fragment of a sentence, on one line: ``<!-- generated: fig NAME -->`` ... its end marker.
_FRAGMENT = re.compile(
    r"<!-- generated: fig (?P<name>[A-Za-z0-9_-]+) -->[^\n]*?<!-- end of generated: fig (?P=name) -->"
)


def _part(sweep: Sweep | None) -> dict:
    if sweep is None:
        return {}
    return {
        name: {
            "seeds": list(sweep.seeds[name]),
            "runs": [
                [r.controller, r.seed, r.status, {} if r.metrics is None else r.metrics.of("peak_error")]
                for r in sweep.rows
                if r.scenario == name
            ],
        }
        for name in claimed_scenarios(sweep.scenarios)
    }


def verdict_data(sweep: Sweep, nominal: Sweep | None = None) -> dict:
    """What the verdict table reads of a sweep and its nominal-plant sweep, as strict-JSON-ready data."""
    return strict_json({"schema": 1, "sweep": _part(sweep), "nominal": _part(nominal)})


def write_verdicts(sweep: Sweep, nominal: Sweep | None, out: Path) -> None:
    """``out/verdicts.json`` (atomically)."""
    atomic_write_text(Path(out) / "verdicts.json", json.dumps(verdict_data(sweep, nominal), indent=1) + "\n")


#: One run of the verdict data (:func:`verdict_data`): controller, seed, status and per-joint peak error (rad).
_RUN_ROW = tuple[str, int, str, dict[str, float | None]]


def _sweep(part: dict, nominal: bool) -> Sweep | None:
    if not part:
        return None
    scenarios = {}
    for name in part:
        sc = load_scenario(name)
        scenarios[name] = sc.replace(uncertainty=dict(deviation_scale=0.0)) if nominal else sc
    rows = [
        RunResult(name, c, s, status, metrics=RunMetrics({"peak_error": peaks}))
        for name, p in part.items()
        for c, s, status, peaks in from_plain(p["runs"], list[_RUN_ROW], f"{name}.runs")
    ]
    return Sweep(
        scenarios,
        {n: tuple(p["seeds"]) for n, p in part.items()},
        {n: Prediction({}, sc.timing.control_rate) for n, sc in scenarios.items()},  # verdicts read no loop
        {},
        rows=rows,
    )


def verdicts_from_data(data: dict) -> str:
    """The verdict table (:func:`nlhinf.analysis.tables.verdict_table`) recomputed from :func:`verdict_data`."""
    return verdict_table(_sweep(data["sweep"], False), nominal=_sweep(data["nominal"], True))


def readme_block(path: str | Path | dict = VERDICTS) -> str:
    """The README's generated block: the markers around the table recomputed from ``path`` (or its data)."""
    data = path if isinstance(path, dict) else json.loads(Path(path).read_text())
    table = verdicts_from_data(data)
    return f"{BEGIN}\n\n{table}\n\n{END}"


def readme_text(text: str, data: dict, name: str = "README.md") -> str:
    """``text`` (a README's) with its verdict block recomputed from ``data`` (:func:`verdict_data`).

    Raises
    ------
    ValueError
        If the text has not exactly one pair of markers.
    """
    if text.count(BEGIN) != 1 or text.count(END) != 1 or text.index(BEGIN) > text.index(END):
        raise ValueError(f"{name} must hold one pair of verdict markers ({BEGIN!r} ... {END!r})")
    head, rest = text.split(BEGIN)
    _, tail = rest.split(END)
    return head + readme_block(data) + tail


def update_readme(readme: str | Path, data: str | Path = VERDICTS) -> bool:
    """Rewrite ``readme``'s block between the markers from ``data``; whether it changed.

    Raises
    ------
    ValueError
        If the README has not exactly one pair of markers.
    """
    readme = Path(readme)
    text = readme.read_text()
    new = readme_text(text, json.loads(Path(data).read_text()), str(readme))
    if new != text:
        atomic_write_text(readme, new)
    return new != text


# ----------------------------------------------------------------------------------------------------------
# docs/: the results of a bench (summary.json, robustness profiles) and the shipped scenario files


def results_data(results: str | Path) -> dict:
    """What the docs' tables read of a bench's results folder, as strict-JSON-ready data.

    The bench's library versions and machine (``versions``, ``machine``) where ``summary.json`` records them;
    per scenario its seeds and joints; per run ``[scenario, controller, seed, status, {metric: per-joint
    list}]`` for :data:`DOC_METRICS`; per profiled scenario (``robustness/NAME/robustness.json``) its
    seeds, levels, median peak errors and failure counts.

    Raises
    ------
    OSError, ValueError, KeyError
        If the folder holds no readable ``summary.json`` (or a profile is not one).
    """
    results = Path(results)
    summary = json.loads((results / "summary.json").read_text())
    joints = {}
    runs = []
    for r in summary["runs"]:
        metrics = r.get("metrics") or {}
        peak = metrics.get("peak_error") or {}
        joints.setdefault(r["scenario"], list(peak))
        values = {m: [metrics[m][j] for j in joints[r["scenario"]]] for m in DOC_METRICS if m in metrics}
        runs.append([r["scenario"], r["controller"], r["seed"], r["status"], values])
    profiles = {}
    for _, p in bench_profiles(results):
        keep = ("scenario", "joints", "seeds", "levels", "median_peak_error", "failures")
        profiles[p["scenario"]] = {k: p[k] for k in keep}
    versions = {k: summary[k] for k in ("versions", "machine") if k in summary}
    data = {"schema": 1, **versions, "seeds": summary["seeds"], "joints": joints, "runs": runs, "robustness": profiles}
    return strict_json(data)


def _results_sweep(data: dict) -> Sweep:
    """A :class:`~nlhinf.sweep.bench.Sweep` of the extract's runs (metrics not in it read as missing: NaN in
    :meth:`~nlhinf.loop.metrics.RunMetrics.array`, empty in ``of``)."""
    scenarios = {name: _scenario(name) for name in data["seeds"]}
    rows = []
    for name, c, s, status, values in data["runs"]:
        metrics = {m: dict(zip(data["joints"][name], v)) for m, v in values.items()}
        rows.append(RunResult(name, c, s, status, metrics=RunMetrics(metrics)))
    return Sweep(
        scenarios,
        {n: tuple(s) for n, s in data["seeds"].items()},
        {n: Prediction({}, sc.timing.control_rate) for n, sc in scenarios.items()},  # verdicts read no loop
        {},
        rows=rows,
    )


@functools.cache
def _scenario(name: str) -> Scenario:
    """A shipped scenario, loaded once per process (scenarios are frozen)."""
    return load_scenario(name)


@dataclasses.dataclass
class Bench:
    """The results extract (:func:`results_data`) of one bench and the sweep built from it once, for the blocks;
    ``verdicts`` the bench's :func:`verdict_data` (None: the committed :data:`VERDICTS`, read when needed);
    ``studies`` the studies beside the bench by name (None: the committed ones, :mod:`nlhinf.app.studies`)."""

    data: dict
    verdicts: dict | None = None
    studies: dict | None = None

    @property
    def verdict_data(self) -> dict:
        if self.verdicts is None:
            self.verdicts = json.loads(VERDICTS.read_text())
        return self.verdicts

    @property
    def study_data(self) -> dict:
        if self.studies is None:
            self.studies = load_studies()
        return self.studies

    @functools.cached_property
    def sweep(self) -> Sweep:
        return _results_sweep(self.data)


def _scenario_block(bench: Bench, name: str) -> str:
    """One scenario's median [IQR] peak and steady-state errors and its paired ratios (the report's tables)."""
    result = from_sweep(bench.sweep, name)
    tables = (metric_table(result, "peak_error"), metric_table(result, "steady_state_error"))
    return "\n\n".join(t.markdown() for t in (*tables, ratio_table(result, ci=True)))


def _ablation_block(bench: Bench, base: str) -> str:
    """The report's ablation table of ``base`` without the boundary-layer predictions (not in the extract:
    ``python -m nlhinf check SCENARIO --seeds N`` prints them)."""
    sweep = bench.sweep
    table = ablation(sweep, ablation_groups(sweep)[base])
    return table.without("predicted (boundary-layer check)", "agrees").markdown()


def _robustness_block(bench: Bench, name: str) -> str:
    """The report's robustness summary table of ``name`` (the largest departure each controller tolerates)."""
    return robustness_table(ProfileResult.from_json(bench.data["robustness"][name]), _scenario(name))


def _diagonal(matrix: np.ndarray) -> str:
    d = np.diag(matrix)
    if np.allclose(matrix, np.diag(d)) and np.all(d == d[0]):
        return f"{d[0]:.4g} I"
    return "diag(" + ", ".join(f"{x:.4g}" for x in d) + ")"


def _robust_text(sc: Scenario) -> str:
    r = sc.robust
    bounds = "computed bounds" if r.bounds is None else "bounds as given"
    return f"ε = {r.epsilon:g}, {bounds}, φ on {r.phi}, layer {r.layer}"


def _scenarios_block(robot: str) -> str:
    """The shipped scenarios of ``robot`` (from ``benchmarks/scenarios/*.toml``): rates, weights, robust term."""
    columns = ("scenario", "base", "control rate (Hz)", "physics step (ms)", "Q1, Q2, Q3", "R", "robust term",
               "description")  # fmt: skip
    rows = []
    for path in sorted(SCENARIO_DIR.glob("*.toml")):
        sc = load_scenario(path.stem)
        if sc.robot.name != robot:
            continue
        w, t = sc.weights, sc.timing
        q = ", ".join(_diagonal(m) for m in (w.Q1, w.Q2, w.Q3))
        base = f"`{sc.base}`" if sc.base else "–"
        rate, step = f"{t.control_rate:g}", f"{t.physics_timestep * 1e3:g}"
        rows.append((f"`{sc.name}`", base, rate, step, q, _diagonal(w.R), _robust_text(sc), sc.description))
    return Table(columns, tuple(rows)).markdown()


#: The scenario whose ``[robust.bounds]`` are the paper's printed constants (Section 6), and the bounds shown.
PAPER_BOUNDS = "two_link_paper"
_BOUND_ROWS = {
    "alpha": "α = sup ‖M⁻¹M̂ − I‖",
    "M_bar": "M̄ = sup ‖M⁻¹‖",
    "Q_max": "Q_max = sup ‖q̈_r‖",
    "gamma_v": "γ_v (‖ΔC q̇‖ ≤ γ_v‖q̇‖²)",
    "gamma_g": "γ_g (‖ΔG‖ ≤ γ_g)",
}


def _bounds_block(name: str) -> str:
    """Section 5's bounds: the paper's printed constants beside :func:`nlhinf.control.bounds.compute_bounds`
    over ``name``'s bound box and over its whole box (every perturbed parameter)."""
    from ..control.bounds import compute_bounds

    sc = load_scenario(name)
    whole = sc.replace(uncertainty=dict(bound_parameters=sc.uncertainty.parameters))
    ours, box = (compute_bounds(s, s.nominal_model()).as_dict() for s in (sc, whole))
    paper = load_scenario(PAPER_BOUNDS).robust.bounds
    params = ", ".join(sc.uncertainty.bound_parameters)
    frac = f"±{sc.uncertainty.fraction:.0%}"
    paper_title, ours_title = f"paper (as printed, `{PAPER_BOUNDS}`)", f"`{name}`, box of {params} ({frac})"
    columns = ("bound", paper_title, ours_title, f"whole {frac} box")
    rows = tuple((t, f"{paper[k]:.5g}", f"{ours[k]:.4g}", f"{box[k]:.4g}") for k, t in _BOUND_ROWS.items())
    return Table(columns, rows).markdown()


def _summary_block(bench: Bench, _arg: str) -> str:
    return summary_table(bench.sweep)


def _arms_block(bench: Bench, _arg: str) -> str:
    """The cross-robot table of the bench's real arms (:func:`nlhinf.analysis.tables.arms_table`)."""
    return arms_table(bench.sweep)


# ----------------------------------------------------------------------------------------------------------
# docs/performance.md: the speed issue's measurements (benchmarks/performance.py)

#: Where ``benchmarks/performance.py`` writes the speed measurements the performance blocks read
#: (``benchmarks/data/performance.json``).
PERFORMANCE = BENCH_DATA_DIR / "performance.json"


def _performance_data() -> dict:
    """:data:`PERFORMANCE`'s content ({} if absent: each block says what to run)."""
    return json.loads(PERFORMANCE.read_text()) if PERFORMANCE.is_file() else {}


#: Block kinds: ``KIND`` -> function of (the bench's results, the block's argument) -> markdown.
BLOCKS: dict[str, Callable[[Bench, str], str]] = {
    "summary": _summary_block,
    "arms": _arms_block,
    "scenario": _scenario_block,
    "ablation": _ablation_block,
    "robustness": _robustness_block,
    "scenarios": lambda _data, robot: _scenarios_block(robot),
    "bounds": lambda _data, name: _bounds_block(name),
    "verdicts": lambda bench, _arg: verdicts_from_data(bench.verdict_data),
    "performance": lambda _data, kind: performance_block(kind, _performance_data()),
}


def _source(kind: str) -> str:
    if kind == "verdicts":
        return "benchmarks/data/verdicts.json"
    if kind == "performance":
        return "benchmarks/data/performance.json"
    return "benchmarks/scenarios/*.toml" if kind in ("scenarios", "bounds") else "benchmarks/data/results.json"


def block(key: str, data: dict | Bench) -> str:
    """The generated block ``key`` (``"KIND ARG"``), markers included, computed from ``data``
    (:func:`results_data`, or a :class:`Bench` of it)."""
    kind, _, arg = key.partition(" ")
    body = BLOCKS[kind](data if isinstance(data, Bench) else Bench(data), arg)
    return (
        f"<!-- generated: {key}; by `python -m nlhinf docs results` from {_source(kind)} -->\n\n"
        f"{body}\n\n<!-- end of generated: {key} -->"
    )


def fragment(name: str, data: dict | Bench) -> str:
    """The generated fragment ``name`` of a sentence (:data:`nlhinf.app.prose.FRAGMENTS`), markers included."""
    text = fragment_text(name, data if isinstance(data, Bench) else Bench(data))
    return f"<!-- generated: fig {name} -->{text}<!-- end of generated: fig {name} -->"


def fragments_in(text: str) -> list[str]:
    """The names of the generated fragments of a markdown text, in order."""
    return [m["name"] for m in _FRAGMENT.finditer(text)]


def blocks_in(text: str) -> list[str]:
    """The keys of the generated blocks of a markdown text, in order."""
    return [m["key"] for m in _BLOCK.finditer(text)]


def blocks_text(text: str, data: dict | Bench, name: str = "page") -> str:
    """``text`` (a markdown page's) with every generated block recomputed from ``data``.

    Raises
    ------
    ValueError
        If a block names an unknown kind.
    """
    bench = data if isinstance(data, Bench) else Bench(data)
    for key in blocks_in(text):
        if key.partition(" ")[0] not in BLOCKS:
            raise ValueError(f"{name}: unknown generated block {key!r} (kinds: {', '.join(BLOCKS)})")
    for fig in fragments_in(text):
        if fig not in FRAGMENTS:
            raise ValueError(f"{name}: unknown generated fragment {fig!r} (fragments: {', '.join(FRAGMENTS)})")
    text = _BLOCK.sub(lambda m: block(m["key"], bench), text)
    return _FRAGMENT.sub(lambda m: fragment(m["name"], bench), text)


def update_blocks(path: str | Path, data: dict | Bench) -> bool:
    """Rewrite every generated block of the markdown file ``path`` from ``data``; whether it changed.

    Raises
    ------
    ValueError
        If a block names an unknown kind.
    """
    path = Path(path)
    text = path.read_text()
    new = blocks_text(text, data, str(path))
    if new != text:
        atomic_write_text(path, new)
    return new != text


def _results_text(data: dict) -> str:
    """The extract as committed: one line per run, so that a rerun's diff shows which runs moved."""
    head = {k: v for k, v in data.items() if k != "runs"}
    runs = ",\n".join(json.dumps(r, allow_nan=False) for r in data["runs"])
    return json.dumps(head, indent=1, allow_nan=False)[:-2] + ',\n "runs": [\n' + runs + "\n ]\n}\n"


def _render_pages(readme: Path, docs: Path, bench: Bench, results: str | Path | None) -> dict[Path, str]:
    """Every page's text with its generated parts from ``bench``; a part that reads what the bench lacks (a
    scenario or profile it did not run) is one line."""
    pages = {}
    for page in [readme, *sorted(docs.glob("*.md"))]:
        text = page.read_text()
        try:
            if page == readme:
                text = readme_text(text, bench.verdict_data, str(readme))
            pages[page] = blocks_text(text, bench, str(page))
        except (KeyError, IndexError) as exc:
            source = "the committed data" if results is None else str(results)
            raise ResultsFolderError(
                f"{page} reads {exc} that {source} does not hold (a bench of every scenario the pages read, as"
                " make bench runs, fills them); nothing was written"
            ) from None
    return pages


def regenerate(
    results: str | Path | None, readme: str | Path, docs: str | Path, echo: Callable[[str], object] | None = None
) -> list[Path]:
    """``python -m nlhinf docs RESULTS``: check the bench, then replace its data in ``benchmarks/data/`` and every
    generated block as one set.

    :func:`nlhinf.app.bench_check.verify_bench` checks that ``RESULTS`` is a complete bench of this code; then
    :data:`VERDICTS` (a copy of ``RESULTS/verdicts.json``), :data:`RESULTS` (:func:`results_data`), the
    README's verdict block and every generated block of ``docs/*.md`` are computed in memory and written by
    :func:`nlhinf.atomic.replace_all` (all staged, then renamed): a refusal or a failure leaves every file as it
    was. With ``results=None`` (``docs --committed``) it copies nothing and rewrites the blocks from the
    committed files, as after a change of the code that formats them. ``echo`` gets a note when the bench's
    library versions differ from the committed data's (:func:`nlhinf.app.bench_check.version_note`). Returns
    the pages that changed.

    Raises
    ------
    ResultsFolderError
        If ``RESULTS`` is not a complete bench of this code.
    ValueError
        If a markdown file's markers are not well formed.
    """
    files: dict[Path, str] = {}
    if results is None:
        verdicts, data = json.loads(VERDICTS.read_text()), json.loads(RESULTS.read_text())
        note = environment_note(data)
        if note and echo is not None:
            echo(note)
    else:
        verify_bench(results)
        text = (Path(results) / "verdicts.json").read_text()
        verdicts, data = json.loads(text), results_data(results)
        files = {VERDICTS: text, RESULTS: _results_text(data)}
        data = json.loads(files[RESULTS])  # the blocks read what the tests will read
        note = version_note(json.loads(RESULTS.read_text()), data) if RESULTS.is_file() else None
        if note and echo is not None:
            echo(note)
    pages = _render_pages(Path(readme), Path(docs), Bench(data, verdicts), results)
    changed = [p for p, t in pages.items() if p.read_text() != t]
    replace_all({**files, **{p: pages[p] for p in changed}})
    return changed
