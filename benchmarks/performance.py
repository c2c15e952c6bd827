"""The speed issue's measurements as data: runs the benchmark scripts and writes ``benchmarks/data/performance.json``.

    python benchmarks/performance.py [--only PART,...] [--drake-python PATH] [--out PATH]

Each part runs its commands in fresh processes (``PYTHONPATH`` the checkout)
and keeps their ``--json`` figures with the command, the date, the commit and
the machine (CPU model, cores, versions of Python, MuJoCo and numpy, load
average before and after); a rerun of some parts (``--only``) replaces those
and keeps the others, so that they can be measured again on a quiet machine.

* profile: ``sweep_profile.py two_link rm10_rule --seeds 2``, CPU per part;
* recording: ``recording_cost.py two_link rm10_rule --compare``, CPU us and
  bytes per recorded period for each compression, beside the bare physics;
* efficiency: the wall and CPU time of the efficiency's recorded sweep,
  with ``bench_floor.py two_link --seeds 16`` and the same sweep profiled in one worker;
* floor: ``bench_floor.py`` of every scenario of a bench's journal (``--bench-out``'s, else ``results/``),
  the floor of ``make bench`` (each run to its own end: after ``make bench``, or ``--only bench,floor``);
* drake: ``peer_drake.py`` with ``--drake-python`` (skipped when it cannot import pydrake);
* kernels: ``kernel_cost.py two_link rm10_rule arm_xarm7 --compile``, the laws' CPU us per run-period on
  the numpy path and the compiled kernels, the solve of eq. (28) alone and the kernels' first use;
* bench (only when named, about as long as ``make bench``): the wall and CPU
  time of ``python -m nlhinf bench``, what ``make bench`` runs, into a temporary folder
  (or ``--bench-out results``, which then serves as the bench's own results);
* work (only when named, about as long as the bench on two cores): ``sweep_profile.py`` of every scenario
  with the bench's defaults, in two processes at once (each scenario's bench in one worker): the CPU of the
  runs' physics, controllers and recordings, the floor above the bare physics that ``make bench`` is held to.

``python -m nlhinf docs --committed`` then rewrites the performance blocks
of ``docs/performance.md`` from the file.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from nlhinf.atomic import atomic_write_text

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "benchmarks" / "data" / "performance.json"
#: The efficiency's sweep (issue 22): its seeds and workers.
EFFICIENCY_SEEDS, EFFICIENCY_WORKERS = 16, 2
PARTS = ("profile", "recording", "efficiency", "floor", "drake", "kernels", "bench", "work")
#: What runs without ``--only``: every part but the two as long as the bench (the bench, its work).
DEFAULT = PARTS[:-2]


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo``, else :func:`platform.processor`)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def versions(python: str) -> dict:
    """Python, MuJoCo and numpy versions of the interpreter ``python``."""
    code = "import json, platform, mujoco, numpy; print(json.dumps(dict(python=platform.python_version(), "
    code += "mujoco=mujoco.__version__, numpy=numpy.__version__)))"
    return json.loads(subprocess.check_output([python, "-c", code], text=True))


def commit() -> str:
    """The checkout's commit, ``+`` when tracked files differ from it."""
    head = subprocess.check_output(["git", "-C", str(ROOT), "rev-parse", "HEAD"], text=True).strip()
    # the json this driver writes is not the code measured: a rerun of some parts after others must not mark it
    paths = ["--", ".", f":!{OUT.relative_to(ROOT)}"]
    dirty = subprocess.run(["git", "-C", str(ROOT), "diff", "--quiet", "HEAD", *paths], check=False).returncode != 0
    return head + ("+" if dirty else "")


def timed(argv: list[str]) -> tuple[float, float]:
    """Run ``argv`` from the checkout's root; its wall seconds and CPU seconds (user + system, its children's
    included: the workers of a sweep). Its output goes to this process's standard error.

    Raises
    ------
    subprocess.CalledProcessError
        If it exits with a status other than 0.
    """
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(argv, cwd=ROOT, env=env, check=True, stdout=sys.stderr)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def script(tmp: Path, name: str, *args: str, python: str = sys.executable) -> tuple[str, dict]:
    """Run ``benchmarks/NAME.py ARGS --json FILE``: the command as the docs cite it, and the figures."""
    out = tmp / f"{name}.json"
    timed([python, str(ROOT / "benchmarks" / f"{name}.py"), *args, "--json", str(out)])
    return " ".join(["python", f"benchmarks/{name}.py", *args]), json.loads(out.read_text())


def profile(tmp: Path, _args) -> dict:
    command, data = script(tmp, "sweep_profile", "two_link", "rm10_rule", "--seeds", "2")
    return dict(command=command, **data)


def recording(tmp: Path, _args) -> dict:
    command, data = script(tmp, "recording_cost", "two_link", "rm10_rule", "--compare", "--repeats", "5")
    return dict(command=command, **data)


def efficiency(tmp: Path, _args) -> dict:
    """The efficiency's sweep timed (wall, CPU), its floor, and the same sweep profiled in one worker."""
    args = ["two_link", "--seeds", str(EFFICIENCY_SEEDS)]
    flags = ["--no-speed", "--no-robustness"]
    bench = ["-m", "nlhinf", "bench", *args, "--workers", str(EFFICIENCY_WORKERS), *flags]
    wall, cpu = timed([sys.executable, *bench, "--out", str(tmp / "efficiency")])
    # the floor of the very runs timed: each to its own end, read from that sweep's journal
    floor_command, floor = script(tmp, "bench_floor", *args, "--journal", str(tmp / "efficiency"))
    floor_command = floor_command.replace(str(tmp / "efficiency"), "TMP")
    profile_command, prof = script(tmp, "sweep_profile", *args, *flags, "--warm-design")  # as the timed bench
    return dict(
        command=" ".join(["python", *bench, "--out", "TMP"]),
        workers=EFFICIENCY_WORKERS,
        wall_s=wall,
        cpu_s=cpu,
        floor_command=floor_command,
        floor=floor["scenarios"]["two_link"],
        profile_command=profile_command,
        profile=prof,
    )


def floor(tmp: Path, args) -> dict:
    """``bench_floor.py`` of the bench's journal: ``--bench-out``'s, else ``results/`` (`make bench`'s)."""
    journal = args.bench_out or str(ROOT / "results")
    command, data = script(tmp, "bench_floor", "--journal", journal)
    return dict(command=command.replace(str(ROOT) + "/", ""), **data)


def drake(tmp: Path, args) -> dict | None:
    python = args.drake_python
    if subprocess.run([python, "-c", "import pydrake"], capture_output=True, check=False).returncode != 0:
        print(f"performance: {python} cannot import pydrake: the drake part is skipped", file=sys.stderr)
        return None
    command, data = script(tmp, "peer_drake", "--seeds", "3", "--repeats", "5", python=python)
    return dict(command=f"PYTHONPATH=$PWD {python} {command.removeprefix('python ')}", **data)


def kernels(tmp: Path, _args) -> dict:
    """The built-in laws' cost on either path, three scenarios of 2, 6 and 7 joints (issue 33, item 1)."""
    args = ("two_link", "rm10_rule", "arm_xarm7", "--periods", "1000", "--rounds", "5", "--compile")
    command, data = script(tmp, "kernel_cost", *args)
    return dict(command=command, **data)


def bench(tmp: Path, _args) -> dict:
    """``python -m nlhinf bench`` (every scenario and default, as ``make bench``) timed, and its summary's
    ``wall_s`` (the sweep's own part: the design and the runs)."""
    # --bench-out keeps the bench's folder (e.g. results/, for `nlhinf docs results`): this part is then `make bench`
    out = Path(_args.bench_out) if _args.bench_out else tmp / "results"
    wall, cpu = timed([sys.executable, "-m", "nlhinf", "bench", "--out", str(out), "--overwrite"])
    summary = json.loads((out / "summary.json").read_text())
    return dict(
        command="python -m nlhinf bench --out results --overwrite",
        wall_s=wall,
        cpu_s=cpu,
        sweep_wall_s=summary["wall_s"],
        interrupted=summary["interrupted"],
    )


def work(tmp: Path, args) -> dict:
    """``sweep_profile.py`` of every shipped scenario (every default of the bench), the scenarios dealt to two
    processes that run at once, their figures merged: the CPU of each part of each scenario's bench."""
    from nlhinf.app.scenario_files import available_scenarios

    try:  # the floor measured before weighs each scenario, so that the two processes end together
        floor = json.loads(args.out.read_text())["parts"]["floor"]["scenarios"]
    except (OSError, KeyError, json.JSONDecodeError):
        floor = {}
    weight = {name: floor.get(name, {}).get("bare_cpu_s", 1.0) for name in available_scenarios()}
    halves: list[list[str]] = [[], []]
    load = [0.0, 0.0]
    for name in sorted(weight, key=lambda n: -weight[n]):  # the heaviest first, each to the lighter process
        i = load.index(min(load))
        halves[i].append(name)
        load[i] += weight[name]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    outs = [tmp / f"work{i}.json" for i in range(2)]
    argvs = [[sys.executable, str(ROOT / "benchmarks" / "sweep_profile.py"), *h, "--json", str(o)]
             for h, o in zip(halves, outs)]  # fmt: skip
    procs = [subprocess.Popen(a, cwd=ROOT, env=env, stdout=sys.stderr) for a in argvs]
    codes = [p.wait() for p in procs]
    for argv, code in zip(argvs, codes):
        if code != 0:
            raise subprocess.CalledProcessError(code, argv)
    data = [json.loads(o.read_text()) for o in outs]
    merged = dict(data[0], startup_cpu_s=min(d["startup_cpu_s"] for d in data))
    for key in ("cpu_s", "run_periods", "physics_steps"):
        merged[key] = {name: d[key][name] for d in data for name in d[key]}
    command = "python benchmarks/sweep_profile.py (every scenario, dealt to two processes at once)"
    return dict(command=command, **merged)


def machine(python: str = sys.executable) -> dict:
    return dict(cpu=cpu_model(), cores=os.cpu_count(), **versions(python))


def measure(part: str, tmp: Path, args) -> dict | None:
    """One part's figures with its date, commit and machine (load average at its start and its end)."""
    start, code = os.getloadavg(), commit()  # the code measured, as it was when the part started
    date = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    data = globals()[part](tmp, args)
    if data is None:
        return None
    host = machine(args.drake_python if part == "drake" else sys.executable)
    host.update(load_start=[round(x, 2) for x in start], load_end=[round(x, 2) for x in os.getloadavg()])
    return dict(date=date, commit=code, machine=host, **data)


def parse(argv: list[str] | None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default=",".join(DEFAULT), help=f"comma-separated parts of: {', '.join(PARTS)}")
    ap.add_argument("--drake-python", default=sys.executable, help="a Python that imports pydrake")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--bench-out", default=None, help="the bench part's results folder (default: a temporary one)")
    args = ap.parse_args(argv)
    args.parts = [p.strip() for p in args.only.split(",") if p.strip()]
    unknown = sorted(set(args.parts) - set(PARTS))
    if unknown or not args.parts:
        ap.exit(2, f"performance: unknown part {', '.join(unknown) or '(none)'}; parts: {', '.join(PARTS)}\n")
    return args


def main(argv: list[str] | None = None) -> int:
    args = parse(argv)
    try:
        doc = json.loads(args.out.read_text()) if args.out.exists() else {}
    except json.JSONDecodeError:
        print(f"performance: {args.out} is not JSON: remove it or name another --out", file=sys.stderr)
        return 2
    doc.setdefault("schema", 1)
    results = doc.setdefault("parts", {})
    failed = []
    with tempfile.TemporaryDirectory() as tmp:
        for part in args.parts:
            print(f"performance: {part}", file=sys.stderr, flush=True)
            try:
                data = measure(part, Path(tmp), args)
            except subprocess.CalledProcessError as exc:  # the other parts are still measured
                print(f"performance: {part}: {exc}", file=sys.stderr)
                failed.append(part)
                continue
            if data is not None:
                results[part] = data
                doc["parts"] = {p: results[p] for p in PARTS if p in results}
                atomic_write_text(args.out, json.dumps(doc, indent=1) + "\n")  # each part kept once measured
    print(f"wrote {args.out}; python -m nlhinf docs --committed rewrites docs/performance.md from it")
    if failed:
        print(f"performance: failed: {', '.join(failed)} (kept as measured before)", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
