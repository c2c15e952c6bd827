"""The speed targets of docs/performance.md judged: met or not, the floors and ceilings that stop a missed one.

``benchmarks/performance.py`` measures into ``benchmarks/data/performance.json``;
:func:`performance_block` renders the body of each ``performance KIND`` block
of the page from that file's content (:data:`PERFORMANCE_KINDS`): the line
that names the part's command, machine and date, its table, and each verdict
against :data:`TARGETS` with what stops it when missed (the efficiency's
ceilings, ``make bench``'s floor, the Drake ratios' floor rows, the 6-joint
RNL PID's nominal model and solve of eq. (28)). Every function takes the file's
data as read: :mod:`nlhinf.app.docs` reads the file and writes the pages.
``benchmarks/sweep_profile.py`` prints :func:`profile_rows` too, and
``benchmarks/kernel_cost.py`` :func:`kernel_rows` and :func:`solve_rows`.
"""

from __future__ import annotations

from collections.abc import Callable

from ..control.registry import CONTROLLERS
from ..table import Table

__all__ = [
    "PERFORMANCE_KINDS",
    "TARGETS",
    "kernel_rows",
    "kernel_table",
    "performance_block",
    "profile_rows",
    "profile_table",
    "solve_rows",
]

#: The speed targets: issue 22's efficiency of the recorded sweep and ``make bench``'s wall seconds on two
#: cores; issue 33's ``make bench`` wall over its floor (at most), its linear PID throughput over each Drake
#: reference row (Drake's fastest, Drake at equal accuracy), batched per core and one run at a time, and the
#: RNL PID's cost per run-period on a 6-joint arm over the 2-link's (at most).
TARGETS = {
    "efficiency": 0.8, "bench_s": 120.0, "bench_over_floor": 1.3, "drake_batched": 3.0, "drake_single": 1.5,
    "kernels_ratio": 3.0,
}  # fmt: skip


def _verdict(met: bool) -> str:
    return "**met**" if met else "**not met**"


def _measured(part: dict) -> str:
    """The line that names a part's command, machine and date."""
    m = part["machine"]
    load = " → ".join(f"{a:.2f}" for a in (m["load_start"][0], m["load_end"][0]))
    version = part.get("versions", {}).get("drake")
    drake = f", Drake {version}" if version else ""
    return (
        f"Measured by `{part['command']}` on {m['cpu']} ({m['cores']} cores; Python {m['python']}, "
        f"MuJoCo {m['mujoco']}, numpy {m['numpy']}{drake}; load average {load}), {part['date']}, "
        f"commit `{part['commit'][:9]}`{' with uncommitted changes' if part['commit'].endswith('+') else ''}."
    )


def profile_rows(profile: dict, cpu: dict[str, dict[str, float]]) -> list[str]:
    """benchmarks/sweep_profile.py's table (it prints it, the docs render it) from its ``--json``
    ``profile`` (its parts in order, start-up, run-periods): per scenario of ``cpu`` each part's share of its
    CPU time (start-up included), the CPU seconds and the controllers' CPU per run-period."""
    return profile_table(profile, cpu).markdown().splitlines()


def profile_table(profile: dict, cpu: dict[str, dict[str, float]]) -> Table:
    """:func:`profile_rows` as a table."""
    parts, startup, periods = profile["parts"], profile["startup_cpu_s"], profile.get("run_periods", {})
    rows = []
    for name, r in cpu.items():
        total = r["total"] + startup
        cells = [startup if p == "start-up" else r.get(p, 0.0) for p in parts]
        per = f"{1e6 * r.get('controllers', 0.0) / periods[name]:.1f}" if periods.get(name) else "–"
        rows.append((f"`{name}`", *(f"{100 * c / total:.1f} %" for c in cells), f"{total:.1f}", per))
    return Table(("scenario", *parts, "CPU s", "controllers: µs per run-period"), tuple(rows))


def _profile_block(part: dict) -> str:
    rows = profile_rows(part, part["cpu_s"])
    seeds = "each scenario's own seeds" if part["seeds"] is None else f"{part['seeds']} seeds"
    return "\n".join(
        [
            _measured(part),
            "",
            f"Shares of each scenario's CPU time (`time.process_time`, one worker, {seeds}; a run-period is one"
            " run's control period):",
            "",
            *rows,
        ]
    )


def _recording_block(part: dict) -> str:
    columns = ("scenario", "compression", "write: CPU µs per recorded period", "wall µs", "bytes per recorded period",
               "write / physics (CPU)")  # fmt: skip
    physics, rows = [], []
    for name, sc in part["scenarios"].items():
        physics.append(f"`{name}` {sc['physics_cpu_us']:.1f} µs")
        for s in sc["settings"]:
            label = s["compression"] if s["level"] is None else f"{s['compression']} level {s['level']}"
            if s["compression"] == part["default_compression"] and s["level"] in (None, part["default_level"]):
                label += " (the writer's)"
            rows.append(
                (f"`{name}`", label, f"{s['cpu_us']:.1f}", f"{s['wall_us']:.1f}", f"{s['bytes']:.0f}",
                 f"{s['cpu_us'] / sc['physics_cpu_us']:.2f}")
            )  # fmt: skip
    head = (
        f"{_measured(part)}\n\nOne recording of `{part['controller']}` on seed 0, median of {part['repeats']}; the"
        f" bare physics per control period (CPU): {', '.join(physics)}."
    )
    return head + "\n\n" + Table(columns, tuple(rows)).markdown()


#: A ceiling this close below a target (as a fraction of it) is not called the floor that stops it: the profile's
#: CPU times vary by a few per cent between runs.
CLOSE = 0.98


def _efficiency_gap(ceilings: tuple[float, float, float], prof: dict, parts: list[str], per_period: float,
                    floor: str) -> str:  # fmt: skip
    """Why the efficiency misses its target: the first ceiling below it (physics and controllers; and start-up
    and recordings, ``floor`` says of what; and the report), or else the other parts a cut could remove."""
    target, (ceiling, required, reported) = TARGETS["efficiency"], ceilings
    why = f"the controllers' {per_period:.1f} µs of CPU per run-period (measured by the profile below)"
    cpu = prof.get("report", 0.0), prof.get("plots", 0.0)
    report = f"the report after the last run ({cpu[0]:.1f} s of CPU, its figures {cpu[1]:.1f} s)"
    if ceiling < target:
        return (
            f"The measured floor that stops it: {why} and the physics leave a ceiling of {ceiling:.2f} even with"
            " no other cost, below the target; no cut of the sweep's overhead can remove it."
        )
    if required < CLOSE * target:
        return (
            f"The measured floor that stops it: {floor} leave a ceiling of {required:.2f}, below the target, with"
            f" no report, journal or bookkeeping; {report} and the workers' waits take the rest."
        )
    thin = ""
    if required < target:
        thin = (
            f"Start-up and the runs' physics, controllers and recordings leave a ceiling of {required:.3f}, within"
            f" {100 * (1 - required / target):.1f} % of the target: too close to call from CPU times. "
        )
    if reported < target:
        return thin + (
            f"The measured floor that stops it: {floor} and {report} over the workers leave a ceiling of"
            f" {reported:.2f}, below the target, with no journal or bookkeeping: every bench writes them; the"
            " workers' waits (one batch per controller, the costliest the longest) take the rest."
        )
    rest = {p: prof.get(p, 0.0) for p in parts if p not in ("physics", "controllers", "start-up")}
    big = max(rest, key=rest.get)
    return thin + (
        f"Physics and {why} leave a ceiling of {ceiling:.2f}, above the target: the gap is the sweep's other"
        f" CPU ({sum(rest.values()):.1f} s, the largest part {big}, {rest[big]:.1f} s) and the waits for a core."
    )


def _efficiency_block(part: dict) -> str:
    """The efficiency (bare plants' one-thread wall over the sweep's wall) against its target, and the ceiling
    that the profile's physics and controllers leave (bare plants' CPU times the workers over their CPU)."""
    fl, w = part["floor"], part["workers"]
    prof = part["profile"]["cpu_s"]["two_link"]
    e = fl["bare_wall_s"] / part["wall_s"]
    ceiling = fl["bare_cpu_s"] * w / (prof["physics"] + prof["controllers"])
    # what every recorded sweep must do: start an interpreter, then step, control and record its runs on w workers
    startup = part["profile"]["startup_cpu_s"]
    required_s = startup + (prof["physics"] + prof["controllers"] + prof["recording"]) / w
    required = fl["bare_cpu_s"] / required_s
    # and the report every bench writes after its last run, its figures drawn over the workers too
    reported = fl["bare_cpu_s"] / (required_s + (prof.get("report", 0.0) + prof.get("plots", 0.0)) / w)
    floor = (
        f"start-up ({startup:.2f} s) and the runs' physics, controllers and recordings over the {w} workers"
        f" ({required_s - startup:.2f} s), each a part of any recorded sweep,"
    )
    per_period = 1e6 * prof["controllers"] / part["profile"]["run_periods"]["two_link"]
    ok = e >= TARGETS["efficiency"]
    columns = (
        "runs", "workers", "wall s", "CPU s", "bare plants, one thread: wall s", "CPU s", "recordings: CPU s",
        "efficiency", "target", "ceiling (physics and controllers only)", "ceiling (and start-up, recordings)",
        "ceiling (and the report)",
    )  # fmt: skip
    row = (
        str(fl["runs"]), str(w), f"{part['wall_s']:.1f}", f"{part['cpu_s']:.1f}", f"{fl['bare_wall_s']:.1f}",
        f"{fl['bare_cpu_s']:.1f}", f"{fl['recording_cpu_s']:.1f}", f"{e:.2f}",
        f"≥ {TARGETS['efficiency']:g}: {_verdict(ok)}", f"{ceiling:.2f}", f"{required:.3f}", f"{reported:.2f}",
    )  # fmt: skip
    gaps = (ceiling, required, reported), prof, part["profile"]["parts"], per_period, floor
    verdict = "" if ok else "\n\n" + _efficiency_gap(*gaps)
    profile = profile_rows(part["profile"], {"two_link": prof})
    return (
        f"{_measured(part)} Floor: `{part['floor_command']}`; profile: `{part['profile_command']}`.\n\n"
        + Table(columns, (row,)).markdown()
        + verdict
        + "\n\nThe same sweep in one worker, shares of its CPU time:\n\n"
        + "\n".join(profile)
    )


def _bench_floor_s(floor: dict) -> float:
    """``make bench``'s floor: (bare plants' CPU + recordings' CPU) over the floor machine's cores, s."""
    return (floor["all"]["bare_cpu_s"] + floor["all"]["recording_cpu_s"]) / floor["machine"]["cores"]


def _bench_verdict(floor: dict, bench: dict | None, work: dict | None = None) -> str:
    target, f = TARGETS["bench_s"], _bench_floor_s(floor)
    limit = f"its floor (bare plants + recordings) / cores is {f:.1f} s"
    stop = " The floor is above the target: it is what stops it." if f > target else ""
    if bench is None:
        return (
            f"`make bench`'s wall time is not measured in benchmarks/data/performance.json (`python benchmarks/"
            f"performance.py --only bench`, as long as the bench); against the target of {target:g} s, {limit}." + stop
        )
    ok = bench["wall_s"] <= target
    head = (
        f"{_measured(bench)}\n\n`make bench`: {bench['wall_s']:.1f} s wall ({bench['cpu_s']:.1f} s CPU; the sweep"
        f" {bench['sweep_wall_s']:.1f} s of it), target ≤ {target:g} s: {_verdict(ok)}; {limit}."
    )
    ratio, most = bench["wall_s"] / f, TARGETS["bench_over_floor"]
    over = f" Over its floor: {ratio:.2f}×, target ≤ {most:g}× (issue 33): {_verdict(ratio <= most)}"
    if ratio <= most:
        return head + stop + over + "."
    if work is not None:
        return head + stop + over + ". " + _work_verdict(work, f, bench["wall_s"], floor["machine"]["cores"])
    excess = bench["wall_s"] - f
    return (
        head + stop + over + f"; the {excess:.1f} s above the floor are the bench's other parts (their shares"
        " measured in *Where a sweep's time goes*)."
    )


#: What a bench's runs must compute whatever the harness around them: the plants' steps, the laws' torques and
#: the recordings (sweep_profile.py's parts of those names)
WORK_PARTS = ("physics", "controllers", "recording")


def _work_verdict(work: dict, f: float, wall: float, cores: int) -> str:
    """The measured floor above the bare physics that a missed ``bench_over_floor`` is held against: the CPU of
    the bench's own runs (:data:`WORK_PARTS`, the ``work`` part's profile of every scenario) over ``cores``, and
    whether it alone is above the target's bound ``bench_over_floor`` × ``f`` (then it is what stops it)."""
    rows = work["cpu_s"].values()  # a part the profile never entered (no profile, no recording) is not a key
    cpu = {p: sum(r.get(p, 0.0) for r in rows) for p in WORK_PARTS}
    rest = {p: sum(r.get(p, 0.0) for r in rows) for p in ("design", "speed", "robustness")}
    rest["report and plots"] = sum(r.get("report", 0.0) + r.get("plots", 0.0) for r in rows)
    w, bound = sum(cpu.values()) / cores, TARGETS["bench_over_floor"] * f
    work_line = (
        f"{_measured(work)} The runs' own work (each scenario's bench in one worker): physics {cpu['physics']:.1f},"
        f" the controllers {cpu['controllers']:.1f} and the recordings {cpu['recording']:.1f} CPU s, over {cores}"
        f" cores {w:.1f} s, {w / f:.2f}× the floor"
    )
    others = ", ".join(f"{k} {v:.1f}" for k, v in rest.items())
    if w > bound:
        return (
            work_line + f", above the target's {bound:.1f} s: the measured floor that stops it is the runs' work, the"
            f" controllers' arithmetic on top of the physics. The bench's {wall - w:.1f} s above that work are its"
            f" other parts (CPU s: {others})."
        )
    return (
        work_line + f", within the target's {bound:.1f} s: the gap is the bench's other {wall - w:.1f} s"
        f" (CPU s: {others})."
    )


def _bench_block(data: dict) -> str:
    """The floor of ``make bench`` per scenario and its total, and the bench's wall time against its target."""
    floor = data["floor"]
    columns = ("scenario", "runs", "bare plants, one thread: wall s", "CPU s", "recordings: CPU s", "recorded periods")
    rows = tuple(
        (name if name == "all" else f"`{name}`", str(r["runs"]), f"{r['bare_wall_s']:.1f}", f"{r['bare_cpu_s']:.1f}",
         f"{r['recording_cpu_s']:.1f}", f"{r['recorded_periods']:,}")
        for name, r in [*floor["scenarios"].items(), ("all", floor["all"])]
    )  # fmt: skip
    table = Table(columns, rows).markdown()
    return f"{_measured(floor)}\n\n{table}\n\n" + _bench_verdict(floor, data.get("bench"), data.get("work"))


def _drake_references(part: dict) -> list[tuple[str, dict]]:
    """The Drake rows the targets are held against, ``(name, row)``: Drake's fastest and Drake at equal
    accuracy as peer_drake.py chose them (its ``fastest`` and ``equal_accuracy``; a file without them: the
    fastest row of kind ``drake`` alone)."""
    rows = {r["how"]: r for r in part["throughput"]}
    if "fastest" not in part:
        return [("Drake's fastest", max((r for r in rows.values() if r["kind"] == "drake"), key=lambda r: r["speed"]))]
    refs = [("Drake's fastest", rows[part["fastest"]])]
    if part.get("equal_accuracy") is not None:
        refs.append(("Drake at equal accuracy", rows[part["equal_accuracy"]]))
    return refs


def _drake_ratios(part: dict, speed: float) -> dict[str, float]:
    """The suite's speeds (batched, one run, bare plant, and where measured the floors: the bare plant with the
    nominal model's calls, one run's and the batched loop's) over a Drake row's ``speed``."""
    by = {}
    for row in part["throughput"]:
        by.setdefault(row["kind"], []).append(row["speed"])
    kinds = ("suite_batched", "suite_single", "bare", "floor", "floor_batched")
    return {k: max(by[k]) / speed for k in kinds if k in by}


#: Each Drake target's floor row (kind in peer_drake.py's --json) and what it is, said of its ratio.
_DRAKE_FLOORS = {
    "suite_single": (
        "floor",
        "the bare plant plus the nominal model's calls is {:.2f}×: the least any computed-torque loop in Python"
        " that steps one MuJoCo call at a time can reach",
    ),
    "suite_batched": (
        "floor_batched",
        "the bare plants stepped as the batched loop steps them plus the stacked nominal model's calls are {:.2f}×"
        " per run: the least the batched computed-torque loop can reach",
    ),
}


def _drake_gap(ratios: dict[str, float], key: str, target: float) -> str:
    """What stops the missed Drake target of ``key``: its floor row where measured and below the target, else the
    bare plant where below it, else the controller and the loop (a file without the floor rows: the bare plant)."""
    kind, said = _DRAKE_FLOORS[key]
    floor, bare = ratios.get(kind), ratios["bare"]
    if floor is not None and floor < target:
        return f" (the measured floor that stops it: {said.format(floor)})"
    if bare < target:
        return f" (the measured floor that stops it: the bare MuJoCo plant alone is {bare:.2f}×)"
    with_calls = "" if floor is None else f", with the nominal model's calls {floor:.2f}×"
    return f" (the bare MuJoCo plant alone is {bare:.2f}×{with_calls}: the controller and the loop are the gap)"


def _drake_verdicts(part: dict, name: str, row: dict) -> str:
    """The two targets against one Drake reference row: each ratio, its target, met or not and what stops it."""
    ratios, verdicts = _drake_ratios(part, row["speed"]), []
    for key, what in (("suite_batched", "batched (per core)"), ("suite_single", "one run at a time")):
        target = TARGETS[f"drake_{key.split('_')[1]}"]
        ok = ratios[key] >= target
        text = f"{what} {ratios[key]:.2f}×, target ≥ {target:g}×: {_verdict(ok)}"
        verdicts.append(text if ok else text + _drake_gap(ratios, key, target))
    peaks = "" if row.get("rel") is None else f", peaks within a relative {row['rel']:.2g} of the suite's"
    return f"Against {name} ({row['how']}{peaks}): the linear PID {'; '.join(verdicts)}."


def _drake_block(part: dict) -> str:
    refs = _drake_references(part)
    clock = {"cpu": "CPU"}.get(part.get("clock"), "wall")  # peer_drake.py's --clock (a file without it: wall)
    columns = ("how", "peak error, seed 0 (rad)", "relative to the suite's", f"sim s / {clock} s",
               *(f"over {name}" for name, _ in refs))  # fmt: skip
    rows = []
    for r in part["throughput"]:
        peak = "–" if r.get("peak") is None else ", ".join(f"{v:.4g}" for v in r["peak"])
        rel = "–" if r.get("rel") is None else f"{r['rel']:.2g}"
        ratios = (f"{r['speed'] / ref['speed']:.2f}" for _, ref in refs)
        rows.append((r["how"], peak, rel, f"{r['speed']:.1f}", *ratios))
    agree = max(a["rel"] for a in part["agreement"])
    return "\n\n".join(
        [
            _measured(part),
            Table(columns, tuple(rows)).markdown(),
            *(_drake_verdicts(part, name, row) for name, row in refs),
            f"Peak errors of seeds 0..{len(part['agreement']) - 1} (the Python LeafSystem's against the suite's)"
            f" agree within a relative {agree:.2g}.",
        ]
    )


def kernel_table(rows: list[dict]) -> Table:
    """benchmarks/kernel_cost.py's rows (its ``--json`` ``rows``) as a table: CPU µs per run-period of each path,
    their ratio, the nominal model's calls alone, the RNL PID's solve of eq. (28) alone (its kernel, the law's
    method; – for the other laws), and the largest relative difference of the two paths' torques."""
    columns = ("scenario", "law", "joints", "batch", "numpy", "compiled", "numpy / compiled", "nominal model alone",
               "solve of eq. (28) alone", "largest relative difference")  # fmt: skip
    cells = tuple(
        (f"`{r['scenario']}`", r["label"], str(r["n"]), str(r["batch"]), f"{r['numpy_us']:.1f}",
         f"{r['compiled_us']:.1f}", f"{r['numpy_us'] / r['compiled_us']:.2f}", f"{r['nominal_us']:.1f}",
         "–" if r.get("solve_us") is None else f"{r['solve_us']:.1f}", f"{r['rel_diff']:.1g}")
        for r in rows
    )  # fmt: skip
    return Table(columns, cells)


def kernel_rows(rows: list[dict]) -> list[str]:
    """:func:`kernel_table` as the lines benchmarks/kernel_cost.py prints (the header alone for no rows)."""
    return kernel_table(rows).markdown().splitlines()


def solve_rows(solves: list[dict]) -> list[str]:
    """benchmarks/kernel_cost.py's ``solve`` (the RNL PID's solve of eq. (28) alone, µs per state) as lines."""
    columns = ("scenario", "joints", "reduced system: µs per state", "Schur method: µs per state", "the law's")
    cells = tuple(
        (f"`{s['scenario']}`", str(s["n"]), f"{s['reduced_us']:.1f}", f"{s['schur_us']:.1f}",
         "reduced" if s["path"] == "reduced" else "Schur")
        for s in solves
    )  # fmt: skip
    return Table(columns, cells).markdown().splitlines()


def _span(lo: float, hi: float, spec: str) -> str:
    """``lo to hi`` in ``spec``, or one figure where both print the same."""
    a, b = f"{lo:{spec}}", f"{hi:{spec}}"
    return a if a == b else f"{a} to {b}"


def _robust(row: dict) -> bool:
    """Whether a kernel row's law is the one with the robust term (the RNL PID among the built-ins)."""
    return bool(getattr(CONTROLLERS.get(row["controller"]), "robust_term", False))


def _kernel_summary(rows: list[dict]) -> str:
    """The two paths' largest difference (the worst law's, the others'), what the laws other than the RNL PID
    cost beyond their nominal model, and how much cheaper the RNL PID's compiled period is per scenario."""
    worst = max(rows, key=lambda r: r["rel_diff"])
    others = [r["rel_diff"] for r in rows if r["controller"] != worst["controller"]]
    rest = f"; the other laws' at most {max(others):.1g}" if others else ""
    text = (
        f"Over the states timed, the compiled path's torque differs from the numpy path's by at most"
        f" {worst['rel_diff']:.1g} of its largest entry (the {worst['label']}'s on `{worst['scenario']}`,"
        f" {worst['n']} joints){rest}."
    )
    extra = [r["compiled_us"] - r["nominal_us"] for r in rows if not _robust(r)]
    if extra:
        plus = _span(min(extra), max(extra), ".1f")
        text += f" The laws other than the RNL PID cost their nominal model's calls plus {plus} µs."
    cheaper = {}
    for r in rows:
        if _robust(r):
            cheaper.setdefault(r["scenario"], []).append(r["numpy_us"] / r["compiled_us"])
    if cheaper:
        spans = [f"{_span(min(v), max(v), '.1f')} times on `{name}`" for name, v in cheaper.items()]
        text += f" The RNL PID's compiled period is cheaper than the numpy path's by {', '.join(spans)}."
    return text


def _rnl_row(rows: list[dict], n: int, batch: int) -> dict | None:
    """The RNL PID's row on the first scenario of ``n`` joints at ``batch``, or None."""
    return next((r for r in rows if _robust(r) and r["n"] == n and r["batch"] == batch), None)


def _kernel_gap(part: dict, six: dict, two: dict) -> str:
    """What stops the 6-joint ratio: the nominal model's calls and the law's solve of eq. (28) (``solve_us``,
    timed in the period's rounds; a file without it: the solve table's figure) over the 2-link's period, the
    floor where above the target; else the rest of the 6-joint period."""
    solve = next((s for s in part.get("solve", []) if s["n"] == six["n"]), None)
    us = six.get("solve_us", None if solve is None else solve[f"{solve['path']}_us"])
    if us is None:
        return ""
    method, other = "the solve of eq. (28)", ""
    if solve is not None:
        method = f"the {'Schur' if solve['path'] == 'schur' else 'reduced-system'} solve of eq. (28)"
        name, key = ("reduced system", "reduced_us") if solve["path"] == "schur" else ("Schur method", "schur_us")
        other = f"; the {name} {solve[key]:.1f} µs per state"
    floor = (six["nominal_us"] + us) / two["compiled_us"]
    said = (
        f"the nominal model's calls ({six['nominal_us']:.1f} µs) and {method} ({us:.1f} µs,"
        f" {100 * us / six['compiled_us']:.0f} % of the 6-joint period{other}) together are {floor:.2f}× the 2-link's"
        " period"
    )
    if floor > TARGETS["kernels_ratio"]:
        return f" (the measured floor that stops it: {said})"
    rest = six["compiled_us"] - six["nominal_us"] - us
    return f" ({said}, within the target: the rest of the 6-joint period, {rest:.1f} µs, is the gap)"


def _kernel_verdict(part: dict) -> str:
    """The RNL PID's compiled period one run at a time on 6 joints over the 2-link's against its target (≤ 3×),
    what stops it when missed, and the batched ratio beside it."""
    rows, target = part["rows"], TARGETS["kernels_ratio"]
    six, two = _rnl_row(rows, 6, 1), _rnl_row(rows, 2, 1)
    if six is None or two is None:
        return "The RNL PID's 6-joint over 2-joint ratio is not measured (no RNL PID row of 6 or 2 joints at batch 1)."
    ratio = six["compiled_us"] / two["compiled_us"]
    ok = ratio <= target
    text = (
        f"The RNL PID's compiled period one run at a time on 6 joints (`{six['scenario']}`, {six['compiled_us']:.1f}"
        f" µs) over 2 (`{two['scenario']}`, {two['compiled_us']:.1f} µs): {ratio:.2f}×, target ≤ {target:g}×:"
        f" {_verdict(ok)}"
    )
    if not ok:
        text += _kernel_gap(part, six, two)
    batch = max(part.get("batches", [1]))
    six_b, two_b = _rnl_row(rows, 6, batch), _rnl_row(rows, 2, batch)
    if batch > 1 and six_b is not None and two_b is not None:
        text += f"; batched ({batch} runs) {six_b['compiled_us'] / two_b['compiled_us']:.2f}× per run"
    return text + "."


def _kernels_block(part: dict) -> str:
    """benchmarks/kernel_cost.py's figures: the paths' cost per law and batch, the solve of eq. (28) alone, the
    6-joint ratio against its target, and the kernels' first use."""
    head = (
        f"{_measured(part)}\n\nCPU µs per run-period of `law.compute` (the nominal model's calls included), the"
        f" two paths alternated in {part['rounds']} rounds of {part['periods']} periods in one process, median;"
        " beside them the nominal model's calls alone, the RNL PID's solve of eq. (28) alone (the law's method, in"
        " the same rounds), and the largest difference of the two paths' torques over the states timed, relative"
        " to the largest entry, per period:"
    )
    solve = (
        f"The RNL PID's solve of eq. (28) alone in the kernel (`lyapunov_rows`, batches of {part['solve_batch']}"
        f" states), CPU µs per state:"
    )
    parts = [head, "\n".join(kernel_rows(part["rows"])), _kernel_summary(part["rows"])]
    if part.get("solve"):
        parts += [solve, "\n".join(solve_rows(part["solve"]))]
    parts.append(_kernel_verdict(part))
    first = part.get("first_use")
    if first is not None:
        parts.append(
            "First use, CPU s of a fresh interpreter building and calling every law on `two_link` and `rm10_rule`:"
            f" {first['compile_s']:.1f} s with an empty numba cache (the compile), {first['cache_s']:.2f} s with"
            f" the cache it left, {first['numpy_s']:.2f} s on the numpy path."
        )
    return "\n\n".join(parts)


#: The performance blocks: ``KIND`` -> (the parts of performance.json it needs, function of the file's parts).
PERFORMANCE_KINDS: dict[str, tuple[tuple[str, ...], Callable[[dict], str]]] = {
    "profile": (("profile",), lambda d: _profile_block(d["profile"])),
    "recording": (("recording",), lambda d: _recording_block(d["recording"])),
    "efficiency": (("efficiency",), lambda d: _efficiency_block(d["efficiency"])),
    "bench": (("floor",), _bench_block),
    "drake": (("drake",), lambda d: _drake_block(d["drake"])),
    "kernels": (("kernels",), lambda d: _kernels_block(d["kernels"])),
}


def performance_block(kind: str, data: dict) -> str:
    """The body of block ``performance KIND`` from ``data`` (``benchmarks/data/performance.json``'s content).

    Raises
    ------
    ValueError
        If ``kind`` is not one of :data:`PERFORMANCE_KINDS`.
    """
    if kind not in PERFORMANCE_KINDS:
        raise ValueError(f"unknown performance block {kind!r} (kinds: {', '.join(PERFORMANCE_KINDS)})")
    needs, render = PERFORMANCE_KINDS[kind]
    parts = data.get("parts", {})
    missing = [p for p in needs if p not in parts]
    if missing:
        return f"Not measured yet: `python benchmarks/performance.py --only {','.join(missing)}`."
    return render(parts)
