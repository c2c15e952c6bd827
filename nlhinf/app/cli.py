"""Command line: ``python -m nlhinf COMMAND`` (run, check, converge, robustness, compare, bench, baseline, docs, view,
import-robot).

Each command is one ``_add_COMMAND`` (its arguments) and one ``_COMMAND``
(parsing its input and calling the package: :func:`nlhinf.loop.sim.simulate`,
:mod:`nlhinf.design.stability`, :func:`nlhinf.sweep.bench.run_sweep`, :func:`nlhinf.app.pipeline.run_bench`,
...) and printing what it returns. Bad input ends with one line on stderr naming the problem and exit
status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import signal
import sys
import threading
from pathlib import Path
from typing import NoReturn

from .. import interrupt
from .._version import __version__
from ..analysis.stability_check import CheckOptions, LayerCheck, RuleReport, StabilityCheck, check_stability
from ..codec import strict_json
from ..control.registry import CONTROLLERS, load_entry_points, resolve_controller
from ..errors import (
    BaselineError,
    ModelError,
    PluginError,
    RecordingError,
    ResultsFolderError,
    ScenarioError,
    SchedulerError,
    SynthesisError,
)
from .pipeline import (
    DEFAULT_SEEDS,
    MAX_SEED,
    BenchOptions,
    run_bench,
    seed_range,
    stability_warnings,
)
from .progress import heartbeat, phase
from .rerun_view import ViewOptions, view_recordings
from .robustness_profile import ProfileOptions, run_profile
from .scenario_files import available_scenarios, load_scenario
from .single_run import RunOptions, SingleRun, run_one

__all__ = ["main"]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:
        self.exit(2, f"nlhinf: error: {message}\n")


def _int_in(lo: int, hi: int):
    """An argparse type: an integer within [lo, hi]."""

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
        if not lo <= value <= hi:
            raise argparse.ArgumentTypeError(f"{value} is not within [{lo}, {hi}]")
        return value

    parse.__name__ = "integer"
    return parse


def _rate(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not (math.isfinite(value) and 0 < value <= 1e7):
        raise argparse.ArgumentTypeError(f"{text} is not a control rate in (0, 1e7] Hz")
    return value


_rate.__name__ = "rate"
#: Seeds are non-negative (numpy's generator takes no negative seed), at most MAX_SEED; counts and workers are
#: bounded so a typo cannot ask for a billion runs or processes.
SEED = _int_in(0, MAX_SEED)
SEEDS = _int_in(1, 100_000)
WORKERS = _int_in(0, 256)
RATE = _rate


def _controllers(text: str | None) -> tuple[str, ...] | None:
    """``--controllers a,b,PATH.py:Class`` as registry names (plugins are loaded), or None if not given.

    An empty list or name (``--controllers ,``) and a controller named twice
    are refused: either would silently run something else than was asked.
    """
    if text is None:
        return None
    specs = [spec.strip() for spec in text.split(",")]
    if not any(specs) or not all(specs):
        raise ScenarioError(f"--controllers {text!r} has an empty name: give NAME,NAME,... (omit it for all)")
    names = tuple(resolve_controller(spec) for spec in specs)
    twice = next((n for i, n in enumerate(names) if n in names[:i]), None)
    if twice is not None:
        raise ScenarioError(f"--controllers {text!r} names {twice} twice")
    return names


def _out(text: str) -> str:
    """An argparse type: an output folder, not the empty string (which would mean the current directory)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("an empty output directory: name a folder")
    return text


_out.__name__ = "folder"


def _run(args: argparse.Namespace) -> int:
    """One run (:func:`nlhinf.app.single_run.run_one`): its metrics as a table, or one JSON object."""
    options = RunOptions(controller=resolve_controller(args.controller), seed=args.seed)  # a plugin loads here
    run = run_one(load_scenario(args.scenario), options, note=lambda line: print(line, file=sys.stderr))
    if args.json:
        json.dump(strict_json(run.record()), sys.stdout, indent=2, allow_nan=False)
        sys.stdout.write("\n")
        return 0
    _print_run(run)
    return 0


def _print_run(run: SingleRun) -> None:
    """The run's header, plant factors, divergence and one row per per-joint metric."""
    scenario, tape = run.scenario, run.tape
    print(f"{scenario.name}  controller={run.controller}  seed={run.seed}  rate={scenario.timing.control_rate:g} Hz")
    print("plant factors: " + "  ".join(f"{k}={v:.4f}" for k, v in tape.plant_factors.items()))
    if tape.diverged:
        print(f"DIVERGED at t = {tape.diverged_time:.4f} s: {tape.reason}")
    joints = scenario.robot.joints
    print(f"{'metric':32s}" + "".join(f"{j:>14s}" for j in joints))
    for name in run.metrics.values:
        print(f"{name:32s}" + "".join(f"{v:14.4e}" for v in run.metrics.array(name, joints)))


def _warn(scenario, prediction, controllers, layer=None) -> None:
    """Print the stability warnings that concern ``controllers`` (``layer``: seed -> LayerVerdict of the RNL PID)."""
    for line in stability_warnings(scenario, prediction, controllers, layer):
        print(line, file=sys.stderr)


def _check(args: argparse.Namespace) -> int:
    """The stability check (:func:`nlhinf.analysis.stability_check.check_stability`): findings, verdicts, bounds."""
    options = CheckOptions(rate=args.rate, rule=args.rule, seeds=args.seeds, vertices=args.vertices)
    scenario = load_scenario(args.scenario)
    phase(f"designing and checking {scenario.name} ({scenario.robot.n} joints)")
    check = check_stability(scenario, options)
    _print_check(check)
    if check.layer is not None:
        _print_layer(check.layer)
    if check.rule is not None:
        _print_rule(check.scenario, check.rule)
    return check.status


def _print_check(check: StabilityCheck) -> None:
    """The findings (``finding:`` lines), one verdict row per controller, the bounds, the undesignable ones."""
    scenario, pred = check.scenario, check.prediction
    for f in check.findings:
        print(f"finding: {f.message}")
    print(f"{scenario.name} at {scenario.timing.control_rate:g} Hz (frozen gains along the reference, box vertices)")
    print(f"{'controller':12s}{'radius':>12s}{'min Re':>12s}{'layer at x=0':>14s}{'relay growth':>14s}  verdict")
    for c, r in pred.radius.items():
        layer = pred.layer_radius.get(c)
        layer_s = f"{layer:14.6g}{pred.relay_growth[c]:14.4g}" if layer is not None else f"{'-':>14s}{'-':>14s}"
        print(f"{c:12s}{r:12.6g}{pred.min_real[c]:12.4g}{layer_s}  {check.verdict(c)}")
    if check.torque_limited:
        print(
            "(these verdicts assume unlimited torque: the findings above say the arm cannot be held on its reference)"
        )
    print("bounds: " + "  ".join(f"{k}={v:.5g}" for k, v in check.design.bounds.as_dict().items()))
    for c, reason in pred.undesignable.items():
        print(f"{c:12s}not designable: {reason}")


def _print_rule(scenario, report: RuleReport) -> None:
    """The design rules at the scenario's rate: the scalar w_u, the per-joint R and epsilon, or, where no value
    in a rule's range meets its target, that none does and the best value found (its margin: the smallest real
    part of the sampled modes)."""
    rate, rules = f"rule at {scenario.timing.control_rate:g} Hz", report.rules
    for what, found in (("w_u", rules.scalar), ("per-joint w", rules.per_joint)):
        head = rate if what == "w_u" else f"{rate}, R = w^2 diag(s) per joint"
        if found.value is None:
            print(
                f"{head}: no {what} in [{found.lo:g}, {found.hi:g}] meets the target; best found {what} = "
                f"{found.best:g} (min Re {found.margin:.4g} < 0)"
            )
        elif what == "w_u":
            print(f"{head}: smallest w_u = {found.value:g} (R = {found.value**2:.6g} I)")
        else:
            s = ", ".join(f"{x:g}" for x in rules.scales)
            R = ", ".join(f"{found.value**2 * x:.6g}" for x in rules.scales)
            print(f"{head}: s = [{s}], smallest w = {found.value:g} (R = [{R}])")
    eps = rules.epsilon
    if eps is None:  # the controller min_boundary_layer designs for cannot be designed
        return
    if eps.value is not None:
        print(f"{rate} with this scenario's weights: smallest epsilon = {eps.value:g}")
        return
    wu = rules.scalar.value
    print(
        f"{rate} with this scenario's weights: no epsilon in [{eps.lo:g}, {eps.hi:g}] meets the target; "
        f"best found epsilon = {eps.best:g} (layer min Re {eps.margin:.4g} < 0)"
        + (f"; the scenario's R is below the rule's {wu**2:.6g} I" if report.r_below_rule else "")
    )


def _print_layer(layer: LayerCheck) -> None:
    """The boundary-layer check: one row per seed's plant and, if checked, the box's vertices' verdicts."""
    print(
        f"{layer.controller} boundary layer at the states each run is predicted to visit "
        "(nlhinf.design.boundary_layer): excess = growth per sample of the layer's fastest mode, growth = over the run"
    )
    print(
        f"{'plant':>10s}{'excess':>11s}{'growth':>11s}{'at t (s)':>10s}{'xi max':>11s}{'|w|/eps':>10s}"
        f"{'relay':>8s}  {'verdict':10s}peak |e| (rad) of the reduced model"
    )
    for s, v in zip(layer.seeds, layer.verdicts):
        print(
            f"{'seed ' + str(s):>10s}{v.excess:11.6g}{v.growth:11.3g}{v.worst_time:10.3f}{v.xi_max:11.4g}"
            f"{v.layer_max:10.3g}{v.relay_growth:8.3g}  {v.verdict:10s}" + "  ".join(f"{p:.4e}" for p in v.peak_error)
        )
    if layer.vertices is not None:
        counts = layer.vertices
        print(f"box vertices ({layer.n_vertices}): " + ", ".join(f"{k} {n}" for k, n in sorted(counts.items())))


def _converge(args: argparse.Namespace) -> int:
    """The physics convergence table (:func:`nlhinf.sweep.converge.run_converge`) and its cheapest setting."""
    from ..sweep.converge import ConvergeOptions, format_convergence, run_converge

    scenario = load_scenario(args.scenario)
    result = run_converge(scenario, ConvergeOptions(seeds=args.seeds), note=lambda line: print(line, file=sys.stderr))
    print(format_convergence(result, (scenario.timing.integrator, scenario.timing.physics_substeps)))
    best = result.cheapest()
    print(f"cheapest converged setting: {best[0]} x {best[1]}" if best else "no candidate converged")
    return 0


def _robustness(args: argparse.Namespace) -> int:
    """A robustness profile (:func:`nlhinf.app.robustness_profile.run_profile`): failures per level, the summary."""
    options = ProfileOptions(  # its own refusal (--resume with --overwrite) before a scenario is read
        out=args.out, axes=tuple(args.axis), seeds=args.seeds, workers=args.workers,
        resume=args.resume, overwrite=args.overwrite,
    )  # fmt: skip
    scenario = load_scenario(args.scenario)
    options = dataclasses.replace(options, controllers=_controllers(args.controllers))  # plugins load here
    outputs = run_profile(scenario, options, note=lambda line: print(line, file=sys.stderr))
    if outputs.result is None:  # interrupted: the line on stderr says where the finished runs are
        return outputs.status
    _print_profile(outputs.result, outputs.axes)
    print(outputs.summary())
    print(f"wrote {outputs.out / 'robustness.json'}, summary.md and one figure per axis")
    return outputs.status


def _print_profile(result, axes) -> None:
    """One line per axis: each level's failed runs out of its runs, per controller."""
    for axis, levels in axes:
        print(
            f"{axis}: "
            + "  ".join(
                f"{lv:g}: "
                + ", ".join(
                    f"{c} {result.failures[(axis, lv, c)][0]}/{result.failures[(axis, lv, c)][1]} failed"
                    for c in CONTROLLERS
                    if (axis, lv, c) in result.failures
                )
                for lv in levels
            )
        )


def _compare(args: argparse.Namespace) -> int:
    """``compare`` (:func:`nlhinf.analysis.compare.compare`): the report of a sweep of one scenario."""
    from ..analysis.compare import compare, format_report

    scenario = load_scenario(args.scenario)
    seeds = tuple(seed_range(args.first_seed, args.seeds))
    chosen = _controllers(args.controllers) or tuple(CONTROLLERS)
    phase(f"comparing on {scenario.name}: {len(seeds)} seeds x {len(chosen)} controllers")
    result = compare(scenario, seeds, chosen, workers=args.workers)
    _warn(scenario, result.prediction, tuple(CONTROLLERS), result.layer)
    print(format_report(result))
    return 1 if result.errors else 0  # as bench: a run that raised is a failure of the command


def _bench(args: argparse.Namespace) -> int:
    """The benchmark (:func:`nlhinf.app.pipeline.run_bench`); every input is validated before the results folder
    is created or overwritten."""
    names = args.scenarios or available_scenarios()
    seeds = f" --seeds {args.seeds}" if args.seeds is not None else ""
    options = BenchOptions(  # its own refusals (--resume with --overwrite, ...) before a scenario is read
        out=args.out,
        seeds=args.seeds,
        first_seed=args.first_seed,
        workers=args.workers,
        record=not args.no_record,
        record_every=args.record_every,
        batch=args.batch,
        speed=not args.no_speed,
        robustness=not args.no_robustness,
        executor=args.executor,
        scheduler=args.scheduler,
        resume=args.resume,
        overwrite=args.overwrite,
        command=f"python -m nlhinf bench {' '.join(names)}{seeds}",
    )
    scenarios = [load_scenario(n) for n in names]
    options = dataclasses.replace(options, controllers=_controllers(args.controllers))  # plugins load here
    outputs = run_bench(scenarios, options, echo=print, note=lambda line: print(line, file=sys.stderr))
    reused = f" ({outputs.sweep.reused} reused from the journal)" if outputs.sweep.reused else ""
    failed = f"; {len(outputs.sweep.failed)} runs failed" if outputs.sweep.failed else ""
    recordings = " and the MCAP recordings" if options.record else ""
    print(f"wrote {outputs.report}, summary.json, summary.csv{recordings}{reused}{failed}")
    if outputs.error is not None:  # a Dask cluster lost during the profiles: the outputs are written, then 2
        raise outputs.error
    return outputs.status


def _baseline(args: argparse.Namespace) -> int:
    """The CI baseline (:func:`nlhinf.app.regression.write_baseline`) or its check (:func:`check_baseline`)."""
    from .regression import check_baseline, write_baseline

    if not args.check:
        print(f"wrote {write_baseline(args.path, args.workers)}")
        return 0
    check = check_baseline(args.path, args.workers)
    if check.note:
        print(check.note)
    for line in check.problems:
        print(f"REGRESSION {line}")
    print(f"{len(check.problems)} regressions against {args.path}")
    return 1 if check.problems else 0


def _docs(args: argparse.Namespace) -> int:
    """Check a bench, then replace benchmarks/data/ and the README's and docs/'s generated blocks with it."""
    from .docs import RESULTS, VERDICTS, regenerate

    if not (VERDICTS.parent / "baseline.json").is_file():  # an installed package has no benchmarks/data/ folder
        raise ResultsFolderError(
            f"docs updates a source checkout's benchmarks/data/ folder; {VERDICTS.parent} is not one"
        )
    if (args.results is None) == (not args.committed):
        raise ResultsFolderError("docs takes either a bench's results folder or --committed")
    try:
        changed = regenerate(args.results, args.readme, args.docs, echo=lambda line: print(line, file=sys.stderr))
    except (OSError, ValueError) as exc:
        raise ResultsFolderError(str(exc)) from None
    wrote = "" if args.committed else f"wrote {VERDICTS} and {RESULTS}; "
    print(f"{wrote}updated: {', '.join(map(str, changed)) or 'nothing (already current)'}")
    return 0


def _view(args: argparse.Namespace) -> int:
    """Recordings in Rerun (:func:`nlhinf.app.rerun_view.view_recordings`): an .rrd written, or a viewer spawned."""
    options = ViewOptions(scenario=args.scenario, seed=args.seed, save=args.save)
    outputs = view_recordings(args.path, options, note=lambda line: print(line, file=sys.stderr))
    if outputs.saved is not None:
        print(f"wrote {outputs.saved}")
    return 0


def _import_robot(args: argparse.Namespace) -> int:
    """``import-robot`` (:func:`nlhinf.app.robot_intake.intake`), or ``--list`` of what each source offers."""
    from .robot_intake import IntakeOptions, intake
    from .robot_sources import listing

    if args.list:
        print("\n".join(listing(args.menagerie)))
        return 0
    done = intake(
        IntakeOptions(
            args.source, args.name, Path(args.out), tip=args.tip, locks=tuple(args.lock),
            rule=not args.no_rule, torque_limits=args.torque_limits, menagerie=args.menagerie, base=args.base,
            overwrite=args.overwrite, bench=args.bench, payload=args.payload,
        )
    )  # fmt: skip
    r = done.result
    print("".join(f"note: {note}\n" for note in r.notes) + "".join(f"warning: {f}\n" for f in done.findings), end="")
    print(f"wrote {r.mjcf}, {r.card} and {r.scenario}")
    print(f"joints: {', '.join(r.joints)}; flange: {r.flange}")
    if done.bench_scenario is not None:
        print(f"wrote {done.bench_scenario} (the bench scenario: python -m nlhinf bench {done.bench_scenario})")
    print(f"next: python -m nlhinf compare {done.next_scenario}")
    return 0


def _add_import_robot(sub) -> None:
    """The ``import-robot`` command's arguments."""
    imp = sub.add_parser(
        "import-robot", help="convert a serial arm (URDF, MJCF, Menagerie, example-robot-data) into a robot"
    )
    imp.add_argument(
        "source",
        nargs="?",
        help="a URDF or MJCF file, erd:NAME (example-robot-data) or menagerie:NAME[/MODEL] (MuJoCo Menagerie); "
        "--list shows what each offers",
    )
    imp.add_argument("--name", help="the robot's name: NAME.xml, NAME.toml, scenarios/NAME.toml")
    imp.add_argument("--list", action="store_true", help="print what each source offers and exit")
    imp.add_argument(
        "--menagerie", metavar="PATH", help="a checkout of MuJoCo Menagerie (default: MENAGERIE_ROOT, else the package)"
    )
    imp.add_argument("--out", type=_out, default=".", help="folder to write into (default: the current one)")
    imp.add_argument("--tip", metavar="LINK", help="the flange link (default: the end of the chain)")
    imp.add_argument(
        "--base",
        metavar="LINK",
        help="the link fixed to the world, for an arm on a torso or a mobile base (default: the source's root)",
    )
    imp.add_argument(
        "--lock",
        action="append",
        default=[],
        metavar="JOINT=VALUE",
        help="weld a joint at VALUE rad (repeatable); joints below --tip are welded at 0",
    )
    imp.add_argument(
        "--bench",
        action="store_true",
        help="also write scenarios/arm_NAME.toml: every joint moving inside its limits, step torques, 16 seeds",
    )
    imp.add_argument("--payload", type=float, metavar="KG", help="with --bench: the payload picked up at 3 s (kg)")
    imp.add_argument(
        "--torque-limits",
        metavar="N,N,...",
        help="the moving joints' torque limits (N m, in joint order), in place of the source's (which may have none)",
    )
    imp.add_argument(
        "--no-rule", action="store_true", help="skip the 1 kHz design rule (seconds): the scenario takes R = 0.16 I"
    )
    imp.add_argument(
        "--overwrite",
        action="store_true",
        help="replace NAME's files where they exist (never a robot shipped in the package's mjcf folder)",
    )
    imp.set_defaults(func=_import_robot)


def _add_run(sub) -> None:
    """The ``run`` command's arguments."""
    run = sub.add_parser("run", help="run one controller on one perturbed plant and print its metrics")
    run.add_argument("scenario", help=f"a shipped scenario ({', '.join(available_scenarios())}) or a TOML path")
    run.add_argument(
        "--controller",
        required=True,
        help=f"{', '.join(CONTROLLERS)}, an installed plugin, or a plugin as PATH.py:Class or module:Class",
    )
    run.add_argument("--seed", type=SEED, default=0, help="seed of the plant's parameter draw")
    run.add_argument("--json", action="store_true", help="print one JSON object")
    run.set_defaults(func=_run)


def _add_check(sub) -> None:
    """The ``check`` command's arguments."""
    check = sub.add_parser(
        "check",
        help="predict the sampled-data stability of a scenario",
        description="Print the physics sanity findings of the scenario's nominal model ('finding:' lines: a torque "
        "limit below the gravity torque of the reference, an armature above half a joint's inertia), then the "
        "sampled-data stability verdict of every controller. Exit status 1 if a controller is predicted unstable; "
        "a finding is a warning and leaves the status 0.",
    )
    check.add_argument("scenario")
    check.add_argument("--rate", type=RATE, help="control rate to check instead of the scenario's, Hz")
    check.add_argument("--rule", action="store_true", help="also print the design rule's R and epsilon")
    check.add_argument(
        "--seeds",
        type=_int_in(0, 10_000),
        default=4,
        help="RNL PID: boundary-layer check on the plants of seeds 0..N-1 (default 4)",
    )
    check.add_argument(
        "--vertices", action="store_true", help="RNL PID: also run the boundary-layer check on the box's vertices"
    )
    check.set_defaults(func=_check)


def _add_converge(sub) -> None:
    """The ``converge`` command's arguments."""
    conv = sub.add_parser("converge", help="which integrator and substeps match a 16x finer RK4 reference")
    conv.add_argument("scenario")
    conv.add_argument("--seeds", type=_int_in(1, 100), default=2)
    conv.set_defaults(func=_converge)


def _add_robustness(sub) -> None:
    """The ``robustness`` command's arguments."""
    rob = sub.add_parser("robustness", help="every controller against one departure from the ideal at a time")
    rob.add_argument("scenario")
    rob.add_argument(
        "--axis",
        action="append",
        default=[],
        help="NAME=V1,V2,... (repeatable): noise, encoder, velocity_cutoff, delay, torque_noise, lag, torque_limit, "
        "rate, deviation, param:NAME (default: the scenario's [robustness] table)",
    )
    rob.add_argument("--seeds", type=SEEDS, help="seeds 0..N-1 (default: the scenario's robustness.seeds, else 8)")
    rob.add_argument("--workers", type=WORKERS, default=0)
    rob.add_argument("--controllers", help="comma-separated controllers (default: all registered)")
    rob.add_argument(
        "--out", type=_out, default="results/robustness", help="output directory (default: results/robustness)"
    )
    rob.add_argument("--resume", action="store_true", help="continue an interrupted profile in --out")
    rob.add_argument("--overwrite", action="store_true", help="replace the profile in --out")
    rob.set_defaults(func=_robustness)


def _add_compare(sub) -> None:
    """The ``compare`` command's arguments."""
    comp = sub.add_parser("compare", help="all controllers on the same perturbed plants: medians and paired ratios")
    comp.add_argument("scenario")
    comp.add_argument("--seeds", type=SEEDS, default=16)
    comp.add_argument("--first-seed", type=SEED, default=0)
    comp.add_argument("--workers", type=WORKERS, default=0, help="worker processes (0: all cores)")
    comp.add_argument("--controllers", help="comma-separated controllers (names or plugins; default: all registered)")
    comp.set_defaults(func=_compare)


def _add_bench(sub) -> None:
    """The ``bench`` command's arguments."""
    bench = sub.add_parser("bench", help="the benchmark: sweep, MCAP recordings, summary and report")
    bench.add_argument("scenarios", nargs="*", help="scenarios (default: every shipped one)")
    bench.add_argument(
        "--seeds", type=SEEDS, help=f"seeds per scenario (default: the scenario's, else {DEFAULT_SEEDS})"
    )
    bench.add_argument("--first-seed", type=SEED, default=0)
    bench.add_argument("--workers", type=WORKERS, default=0, help="worker processes (0: all cores)")
    bench.add_argument("--controllers", help="comma-separated controllers (names or plugins; default: all registered)")
    bench.add_argument("--out", type=_out, default="results", help="output directory (default: results)")
    bench.add_argument("--no-record", action="store_true", help="skip the MCAP recordings")
    bench.add_argument(
        "--record-every",
        type=_int_in(1, 1_000_000),
        default=1,
        metavar="K",
        help="record only every K-th seed of each scenario (default 1: every run)",
    )
    bench.add_argument(
        "--batch",
        type=_int_in(1, 4096),
        default=64,
        metavar="K",
        help="runs of a scenario advanced together by the batched loop, at most (default 64; 1: one run at a time)",
    )
    bench.add_argument("--no-speed", action="store_true", help="skip the speed measurement")
    bench.add_argument(
        "--executor",
        choices=("local", "dask"),
        default="local",
        help="local: worker processes here; dask: a Dask cluster (pip install 'nlhinf[dask]')",
    )
    bench.add_argument(
        "--scheduler", help="with --executor dask: the scheduler's address (default: a local cluster of --workers)"
    )
    bench.add_argument(
        "--no-robustness", action="store_true", help="skip the robustness profiles of the scenarios' [robustness]"
    )
    bench.add_argument("--resume", action="store_true", help="continue the sweep in --out: rerun only what is missing")
    bench.add_argument("--overwrite", action="store_true", help="remove the sweep in --out first")
    bench.set_defaults(func=_bench)


def _add_baseline(sub) -> None:
    """The ``baseline`` command's arguments."""
    base = sub.add_parser("baseline", help="write (or --check against) the CI regression baseline")
    base.add_argument("path", nargs="?", default="benchmarks/data/baseline.json")
    base.add_argument("--check", action="store_true", help="compare a fresh run with the baseline instead")
    base.add_argument("--workers", type=WORKERS, default=0)
    base.set_defaults(func=_baseline)


def _add_docs(sub) -> None:
    """The ``docs`` command's arguments."""
    docs = sub.add_parser("docs", help="regenerate the README's and docs/'s tables from a bench's results folder")
    docs.add_argument(
        "results",
        nargs="?",
        help="the bench's --out: a complete bench of this code (checked before anything is written)",
    )
    docs.add_argument(
        "--committed",
        action="store_true",
        help="copy nothing: rewrite the blocks from benchmarks/data/*.json as committed",
    )
    docs.add_argument("--readme", default="README.md")
    docs.add_argument("--docs", default="docs", help="the folder of markdown pages whose generated blocks to rewrite")
    docs.set_defaults(func=_docs)


def _add_view(sub) -> None:
    """The ``view`` command's arguments."""
    view = sub.add_parser("view", help="open recordings in Rerun: the arm in 3-D and the controllers side by side")
    view.add_argument("path", help="an MCAP recording, or a results folder with --scenario and --seed")
    view.add_argument("--scenario")
    view.add_argument("--seed", type=SEED)
    view.add_argument("--save", metavar="FILE.rrd", help="write an .rrd instead of spawning the viewer")
    view.set_defaults(func=_view)


def _stop_signal(signum, frame) -> NoReturn:
    """Ctrl-C, and SIGTERM (what a batch scheduler sends) as Ctrl-C: the same message, outputs and exit status
    130. Noted first (:mod:`nlhinf.interrupt`): a raise that lands in a finaliser is dropped, the note is not."""
    interrupt.request()
    raise KeyboardInterrupt


def _take_signals() -> dict:
    """Put :func:`_stop_signal` in for SIGTERM and for a SIGINT that Python's default handles; the previous ones."""
    previous = {signal.SIGTERM: signal.signal(signal.SIGTERM, _stop_signal)}
    if signal.getsignal(signal.SIGINT) is signal.default_int_handler:  # not an ignored or a caller's own SIGINT
        previous[signal.SIGINT] = signal.signal(signal.SIGINT, _stop_signal)
    return previous


def _give_back_signals(previous: dict) -> None:
    """Put back what :func:`_take_signals` replaced, but not the package's early start-up handler: after the
    command it would call a SIGTERM in the interpreter's shutdown (Dask's teardown) "interrupted", exit 130."""
    for sig, handler in previous.items():
        early = getattr(handler, "__module__", None) == "nlhinf"
        signal.signal(sig, signal.SIG_DFL if handler is None or early else handler)


def main(argv: list[str] | None = None) -> int:
    """The command line (module docstring); SIGTERM is Ctrl-C in every phase while it runs."""
    main_thread = threading.current_thread() is threading.main_thread()
    previous = _take_signals() if main_thread else {}
    interrupt.clear()  # a caller's earlier main([...]) that was interrupted does not stop this one
    try:
        return _main(argv)
    except KeyboardInterrupt:  # while the plugins load or the command line is parsed, before a command runs
        print("nlhinf: interrupted", file=sys.stderr)
        return 130
    finally:
        interrupt.clear()
        _give_back_signals(previous)


def _main(argv: list[str] | None) -> int:
    try:
        load_entry_points()  # installed plugins are choices like the built-ins
    except PluginError as exc:
        print(f"nlhinf: warning: {exc}", file=sys.stderr)
    parser = _Parser(prog="python -m nlhinf", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for add in (
        _add_run,
        _add_check,
        _add_converge,
        _add_robustness,
        _add_compare,
        _add_bench,
        _add_baseline,
        _add_docs,
        _add_view,
        _add_import_robot,
    ):
        add(sub)
    args = parser.parse_args(argv)
    try:
        with heartbeat(args.command, enabled=argv is None):  # a process's command line, not a caller's main([...])
            return args.func(args)
    except (
        ScenarioError,
        ModelError,
        SynthesisError,
        BaselineError,
        RecordingError,
        ResultsFolderError,
        PluginError,
        SchedulerError,
    ) as exc:
        print(f"nlhinf: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("nlhinf: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into head & co.
        sys.stderr.close()
        return 0
