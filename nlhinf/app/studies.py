"""The studies the docs quote beside the bench: profiles and sweeps that ``make bench`` does not run.

Each is one command (:data:`STUDIES`) whose output, cut to what the docs' sentences read, is committed under
``benchmarks/data/`` (:func:`study_path`) and rendered by :mod:`nlhinf.app.prose` like the bench's data. A robustness
profile's extract (:func:`profile_extract`) is its ``robustness.json`` without the intervals, plus what that
file leaves out and a sentence reads: when each failure the seed-by-seed check did not predict diverged, and
the frozen radius of each predicted failure that finished. ``python -m nlhinf.app.studies NAME FOLDER`` writes
a profile's extract from the folder its command wrote; the exponent study's script writes its own file
(``--json``); ``make studies`` reruns them all.
"""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
from pathlib import Path

from ..atomic import atomic_write_text
from ..model.data import BENCH_DATA_DIR, SCENARIO_DIR

__all__ = ["PROFILE_KEYS", "STUDIES", "load_studies", "profile_extract", "rerun", "study_path", "study_text"]

#: Study name -> (its file under ``benchmarks/data/``, the command whose output it is).
STUDIES: dict[str, tuple[str, str]] = {
    "two_link-rate-delay": (
        "profiles/two_link-rate-delay.json",
        "python -m nlhinf robustness two_link --axis rate=1000,500,400,300,250,200 --axis delay=0,1,2,3,4 --seeds 8",
    ),
    "rm10_rule-torque_limit": (
        "profiles/rm10_rule-torque_limit.json",
        "python -m nlhinf robustness rm10_rule --axis torque_limit=1,0.9,0.8,0.7,0.6 --seeds 4",
    ),
    "per_joint_exponent": (
        "per_joint_exponent.json",
        "python benchmarks/per_joint_exponent.py arm_ur5 arm_z1 --p 0.5,0.75,1"
        " --json benchmarks/data/per_joint_exponent.json",
    ),
}
#: What a profile's extract keeps of its ``robustness.json`` (:meth:`nlhinf.analysis.robustness.ProfileResult.to_json`).
PROFILE_KEYS = (
    "scenario",
    "joints",
    "seeds",
    "levels",
    "median_peak_error",
    "failures",
    "predicted_unstable",
    "median_saturation",
    "median_peak_integral_error",
    "failed_seeds",
    "predicted_failing_seeds",
)


def study_path(name: str) -> Path:
    """The committed file of study ``name`` (under ``benchmarks/data/``)."""
    return BENCH_DATA_DIR / STUDIES[name][0]


def load_studies() -> dict[str, dict]:
    """Every committed study's content, by name (a study not committed yet is absent)."""
    return {name: json.loads(study_path(name).read_text()) for name in STUDIES if study_path(name).is_file()}


def _table(rows: list[dict]) -> dict[tuple, object]:
    return {(r["axis"], r["level"], r["controller"]): r["value"] for r in rows}


def _journal_row(folder: Path, scenario, axis: str, level: float, controller: str, seed: int) -> tuple:
    """The level's variant and its journal row of ``controller`` on ``seed`` (matched by the variant's hash)."""
    from ..analysis.robustness import variant

    v = variant(scenario, axis, level, 0).replace(stability=dict(action="warn"))
    for line in (folder / "runs.jsonl").read_text().splitlines():
        row = json.loads(line)
        if (row["scenario_hash"], row["controller"], row["seed"]) == (v.content_hash, controller, seed):
            return v, row
    raise ValueError(f"{folder}: no run of {controller} on seed {seed} at {axis} = {level:g}")


def profile_extract(folder: str | Path, command: str) -> dict:
    """What the docs read of the robustness profile in ``folder`` (the output of ``command``).

    :data:`PROFILE_KEYS` of its ``robustness.json``; ``missed``: per failure the seed-by-seed check did not
    predict, ``[axis, level, controller, seed, diverged_time]`` (s, None where the run did not diverge);
    ``finished``: per predicted failure whose run finished, ``[axis, level, controller, seed, radius, time]``
    (the frozen sampled-data map's worst spectral radius on that seed's plant, and the reference time, s, of
    the frozen state where it is worst).
    """
    from ..design.checked import prepare
    from ..design.stability import predict_seeds
    from .scenario_files import load_scenario

    folder = Path(folder)
    p = json.loads((folder / "robustness.json").read_text())
    scenario = load_scenario(p["scenario"])
    failed, predicted = _table(p["failed_seeds"]), _table(p["predicted_failing_seeds"])
    missed, finished = [], []
    for key in (k for k in failed if k in predicted):  # the rate and delay axes, which the check predicts
        for seed in sorted(set(failed[key]) - set(predicted[key])):
            row = _journal_row(folder, scenario, *key, seed)[1]
            missed.append([*key, seed, row["metrics"].get("diverged_time")])
        for seed in sorted(set(predicted[key]) - set(failed[key])):
            v = _journal_row(folder, scenario, *key, seed)[0]
            pred = predict_seeds(v, prepare(v, (key[2],))[0], [seed], controllers=(key[2],))[seed]
            finished.append([*key, seed, float(pred.radius[key[2]]), float(pred.worst_time[key[2]])])
    return {"command": command, **{k: p[k] for k in PROFILE_KEYS}, "missed": missed, "finished": finished}


def study_text(data: dict) -> str:
    """A study as committed: strict JSON, one line per key and per row of a table, so that a rerun's diff shows
    which rows moved."""
    lines = []
    for key, value in data.items():
        if isinstance(value, list) and value and isinstance(value[0], (dict, list)):
            rows = ",\n".join(f"  {json.dumps(v, allow_nan=False, ensure_ascii=False)}" for v in value)
            lines.append(f" {json.dumps(key)}: [\n{rows}\n ]")
        else:
            lines.append(f" {json.dumps(key)}: {json.dumps(value, allow_nan=False, ensure_ascii=False)}")
    return "{\n" + ",\n".join(lines) + "\n}\n"


def rerun(folder: str | Path, names: tuple[str, ...] | None = None) -> list[Path]:
    """Run each study's command (:data:`STUDIES`; a profile into ``folder/NAME``, replacing it) from the
    checkout's root and write its committed file; the files written, in order (``make studies``)."""
    root, written = SCENARIO_DIR.parent.parent, []
    for name in names or tuple(STUDIES):
        argv = [sys.executable, *shlex.split(STUDIES[name][1])[1:]]
        profile = argv[1:4] == ["-m", "nlhinf", "robustness"]
        if profile:
            argv += ["--out", str(Path(folder) / name), "--overwrite"]
        subprocess.run(argv, check=True, cwd=root)
        if profile:
            atomic_write_text(study_path(name), study_text(profile_extract(Path(folder) / name, STUDIES[name][1])))
        written.append(study_path(name))
    return written


def main(argv: list[str] | None = None) -> int:
    """``python -m nlhinf.app.studies NAME FOLDER``: write profile study NAME's extract of FOLDER;
    ``python -m nlhinf.app.studies --rerun FOLDER``: run every study (:func:`rerun`)."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) == 2 and args[0] == "--rerun":
        for path in rerun(args[1]):
            print(f"wrote {path}")
        return 0
    if len(args) != 2 or args[0] not in STUDIES or not STUDIES[args[0]][1].startswith("python -m nlhinf robustness"):
        profiles = [n for n, (_, c) in STUDIES.items() if "robustness" in c]
        print(f"usage: python -m nlhinf.app.studies {{{','.join(profiles)}}} FOLDER", file=sys.stderr)
        return 2
    name, folder = args
    data = profile_extract(folder, STUDIES[name][1])
    atomic_write_text(study_path(name), study_text(data))
    print(f"wrote {study_path(name)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
