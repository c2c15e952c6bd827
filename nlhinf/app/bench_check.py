"""What ``python -m nlhinf docs RESULTS`` checks before it writes anything: the folder is a complete bench of this code.

:func:`verify_bench` reads the folder as the sweep wrote it (``nlhinf/sweep/journal.py``): the journal
``runs.jsonl`` (every line passes its checksum), ``summary.json`` (not interrupted, every run's row equal
to the journal's last row of its job, every seed of every scenario run by the same controllers, no failed
run), ``verdicts.json`` (every scenario a claim reads that the bench ran, every run equal to the
summary's; its nominal part equal to ``nominal.jsonl``, the nominal plant's runs), every row's code key
and scenario hash those of this checkout, the recordings' SHA-256 where the journal has one, and each
robustness profile's journal complete and of this code. Anything else raises
:class:`~nlhinf.errors.ResultsFolderError` with one line, before a file is touched. :func:`version_note`
says, when the folder's MuJoCo, NumPy and SciPy differ from those of the committed data, whether the
figures still agree within :data:`TOLERANCE`.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

from ..analysis.robustness import plain_level
from ..control.registry import controller_code
from ..errors import ResultsFolderError
from ..model.data import code_version, library_versions
from ..sweep.journal import RunResult, made_by, row_checksum
from .scenario_files import load_scenario

__all__ = [
    "TOLERANCE", "agreement", "bench_profiles", "environment_note", "tolerance_text", "verify_bench", "version_note",
]  # fmt: skip

#: The relative difference between two benches' figures that a change of MuJoCo, NumPy or SciPy is allowed
#: (peaks moved by up to 1.8e-11 from MuJoCo 4.1.0 to 4.2.0); under the same three versions they are equal.
TOLERANCE = 1e-9
#: Fields of a journal row that ``summary.json`` leaves out (``nlhinf/sweep/bench.py``).
_JOURNAL_ONLY = ("trace", "mcap_sha256")


def tolerance_text() -> str:
    """:data:`TOLERANCE` as the docs write it (1e-9)."""
    mantissa, exponent = f"{TOLERANCE:.0e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def _refuse(folder: Path, why: str) -> ResultsFolderError:
    return ResultsFolderError(f"{folder} is not a complete bench of this code: {why}; nothing was written")


def _read_json(folder: Path, name: str) -> dict:
    path = folder / name
    if not path.is_file():
        raise _refuse(folder, f"{name} not found (run make bench, or bench --out {folder}, to the end)")
    try:
        data = json.loads(path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _refuse(folder, f"{name} is not valid JSON ({exc})") from None
    if not isinstance(data, dict):
        raise _refuse(folder, f"{name} is not a JSON object")
    return data


def _journal(folder: Path, name: str = "runs.jsonl") -> dict[tuple, dict]:
    """The journal's last row per job, each as ``summary.json`` writes it; every line must pass its checksum."""
    path = folder / name
    if not path.is_file():
        raise _refuse(folder, f"no journal ({name}): what it files cannot be checked without it")
    rows: dict[tuple, dict] = {}
    for n, line in enumerate(path.read_bytes().splitlines(), 1):
        try:
            row = json.loads(line)
            ok = isinstance(row, dict) and row.get("checksum") == row_checksum(row)
        except (UnicodeDecodeError, json.JSONDecodeError):
            ok = False
        if not ok:
            raise _refuse(folder, f"line {n} of {name} fails its checksum (cut short or edited)")
        result = RunResult.from_json(row)
        rows[(result.scenario, result.controller, result.seed)] = result.to_json()
    return rows


def _check_complete(folder: Path, summary: dict, journal: dict[tuple, dict]) -> None:
    if summary.get("interrupted") is not False:
        raise _refuse(folder, "summary.json says the bench was interrupted (bench --resume finishes it)")
    seeds, runs = summary.get("seeds"), summary.get("runs")
    if not isinstance(seeds, dict) or not isinstance(runs, list):
        raise _refuse(folder, "summary.json has no seeds or runs")
    jobs = {}
    for r in runs:
        key = (r.get("scenario"), r.get("controller"), r.get("seed"))
        row = journal.get(key)
        if row is None or {k: v for k, v in row.items() if k not in _JOURNAL_ONLY} != r:
            raise _refuse(folder, f"summary.json's run {key} is not the journal's")
        jobs.setdefault(key[0], {}).setdefault(key[2], set()).add(key[1])
    # the journal may hold more (a resumed sweep asked fewer seeds): what the summary reads must be its rows
    for name, listed in seeds.items():
        by_seed = jobs.get(name, {})
        if set(by_seed) != set(listed) or len({frozenset(c) for c in by_seed.values()}) != 1:
            raise _refuse(folder, f"scenario {name} has not run every controller on each of its seeds")
    failed = [r for r in runs if r["status"] not in ("ok", "diverged")]
    if failed:
        raise _refuse(folder, f"{len(failed)} runs failed, e.g. {failed[0]['scenario']} {failed[0]['controller']}")


def _shipped(names) -> dict:
    """Each shipped scenario of ``names``, loaded once for every check that reads it; None for one that does not
    load (whatever stops it: the row that names it is refused as not the file it ran)."""
    out = {}
    for name in sorted(names):
        try:
            out[name] = load_scenario(name)
        except Exception:  # noqa: BLE001 - whatever stops the shipped file loading, one line
            out[name] = None
    return out


def _check_code(folder: Path, summary: dict, rows: list[dict], shipped: dict) -> None:
    """Every row of ``rows`` made by this checkout's code and scenario files (``shipped``: :func:`_shipped`)."""
    code = code_version()
    versions = summary.get("versions")
    for r in rows:
        if r["code"] != controller_code(code, r["controller"]):
            here = ", ".join(f"{k} {v}" for k, v in library_versions().items())
            there = "not recorded" if versions is None else ", ".join(f"{k} {v}" for k, v in versions.items())
            raise _refuse(
                folder,
                f"its runs are of code {r['code']}, this checkout is {code} (libraries: the bench's {there};"
                f" here {here}); rerun the bench",
            )
        name, sc = r["scenario"], shipped.get(r["scenario"])
        if sc is None or r["scenario_hash"] != sc.content_hash:
            raise _refuse(folder, f"scenario {name} is not the shipped benchmarks/scenarios/{name}.toml it ran")


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with path.open("rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def _check_recordings(folder: Path, journal: dict[tuple, dict]) -> None:
    for row in journal.values():
        if row.get("mcap") and row.get("mcap_sha256"):
            path = folder / row["mcap"]
            digest = _sha256(path) if path.is_file() else None
            if digest != row["mcap_sha256"]:
                raise _refuse(folder, f"recording {row['mcap']} is missing or not the one the journal filed")


def _check_verdicts(folder: Path, verdicts: dict, runs: list[dict], shipped: dict) -> None:
    """verdicts.json's sweep part: every scenario of the bench that a claim reads, every run equal to the
    summary's; its nominal part: every run equal to the nominal plant's journal (:func:`_check_nominal`)."""
    from ..analysis.report import read_claims

    claimed = {c.scenario for c in read_claims()[1]} & {r["scenario"] for r in runs}
    missing = sorted(claimed - set(verdicts.get("sweep") or {}))
    if missing:
        raise _refuse(folder, f"verdicts.json lacks the runs of {missing[0]}")
    _same_runs(folder, verdicts.get("sweep") or {}, runs, "summary.json's")
    _check_nominal(folder, verdicts.get("nominal") or {}, runs, shipped)


def _same_runs(folder: Path, part: dict, rows: list[dict], whose: str, nominal: bool = False) -> None:
    """Every run of a verdicts.json ``part`` is the row of ``rows`` of its job, status and peaks."""
    by_job = {(r["scenario"], r["controller"], r["seed"]): r for r in rows}
    for name, scenario_part in part.items():
        for controller, seed, status, peaks in scenario_part.get("runs", []):
            r = by_job.get((name, controller, seed))
            if r is None or [r["status"], r["metrics"].get("peak_error", {})] != [status, peaks]:
                what = "nominal-plant run" if nominal else "run"
                raise _refuse(folder, f"verdicts.json's {what} {(name, controller, seed)} is not {whose}")


def _check_nominal(folder: Path, part: dict, runs: list[dict], shipped: dict) -> None:
    """verdicts.json's nominal part against ``nominal.jsonl``: every controller the bench ran on a claimed
    scenario, run on its nominal plant (:func:`~nlhinf.analysis.claims.nominal_plant_scenarios`), each row of
    this code and of that nominal plant's scenario, each run of the part equal to its row."""
    from ..analysis.claims import nominal_plant_scenarios

    laws: dict[str, set[str]] = {}
    for r in runs:
        laws.setdefault(r["scenario"], set()).add(r["controller"])
    variants = nominal_plant_scenarios({name: shipped[name] for name in sorted(laws)})
    if not variants:
        return
    rows = _journal(folder, "nominal.jsonl")
    code, hashes = code_version(), {v.name: v.content_hash for v in variants}
    for (name, controller, seed), r in rows.items():
        if r["code"] != controller_code(code, controller) or hashes.get(name) != r["scenario_hash"]:
            raise _refuse(folder, f"nominal.jsonl's run {(name, controller, seed)} is not of this code and the "
                          "nominal plant of its scenario")  # fmt: skip
    for name in sorted(hashes):
        listed = {c for c, *_ in (part.get(name) or {}).get("runs", [])}
        lacking = sorted(laws[name] - listed)
        if lacking:
            raise _refuse(folder, f"verdicts.json lacks the nominal-plant run of {lacking[0]} on {name}")
    _same_runs(folder, part, list(rows.values()), "nominal.jsonl's", nominal=True)


def _profile_runs(profile: dict) -> int:
    """The runs a complete profile journals: every controller on every seed of each level, the plain level
    (shared by the axes) once."""
    sc = load_scenario(profile["scenario"])
    levels = sum(len([lv for lv in lvs if lv != plain_level(sc, axis)]) for axis, lvs in profile["levels"].items())
    laws = {r["controller"] for r in profile["failures"]}
    return (1 + levels) * len(profile["seeds"]) * len(laws)


def bench_profiles(folder: Path) -> list[tuple[Path, dict]]:
    """The ``robustness.json`` of each profile the bench at ``folder`` made itself (marker "bench-profile"),
    with its content, sorted: a profile another command wrote under ``robustness/`` (``--overwrite`` keeps it)
    is not the bench's. A bench profile's folder is named for its scenario; one that is not is refused."""
    found = []
    for path in sorted(folder.glob("robustness/*/robustness.json")):
        if made_by(path.parent) != "bench-profile":
            continue
        profile = _read_json(path.parent, "robustness.json")
        if profile.get("scenario") != path.parent.name:
            raise _refuse(folder, f"the bench profile robustness/{path.parent.name} holds {profile.get('scenario')!r}")
        found.append((path, profile))
    return found


def _check_profiles(folder: Path) -> None:
    """Each robustness profile's journal: every row of this code, every run of the profile finished."""
    code = code_version()
    for path, profile in bench_profiles(folder):
        name = path.parent.name
        rows = list(_journal(path.parent).values())
        if not rows or any(r["code"] != controller_code(code, r["controller"]) for r in rows):
            raise _refuse(folder, f"the robustness profile {name} is not of this code")
        try:
            expected = _profile_runs(profile)
        except Exception:  # noqa: BLE001 - whatever is wrong with the file, one line
            raise _refuse(folder, f"robustness/{name}/robustness.json is not a profile of a shipped scenario") from None
        finished = sum(r["status"] in ("ok", "diverged") for r in rows)
        if finished != expected:
            raise _refuse(folder, f"the robustness profile {name} holds {finished} of its {expected} runs")


def verify_bench(folder: str | Path) -> dict:
    """Check that ``folder`` holds a complete bench of this checkout's code (module docstring); its summary.

    Raises
    ------
    ResultsFolderError
        With one line saying what is missing or differs.
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise _refuse(folder, "not a folder")
    summary = _read_json(folder, "summary.json")
    verdicts = _read_json(folder, "verdicts.json")
    journal = _journal(folder)
    _check_complete(folder, summary, journal)
    shipped = _shipped({r["scenario"] for r in summary["runs"]})
    _check_code(folder, summary, summary["runs"], shipped)
    _check_recordings(folder, journal)
    _check_verdicts(folder, verdicts, summary["runs"], shipped)
    _check_profiles(folder)
    return summary


def agreement(old: dict, new: dict) -> tuple[int, int, float]:
    """How two results extracts (``benchmarks/data/results.json``) agree: figures compared, those beyond
    :data:`TOLERANCE` relative, and the largest relative difference.

    Every run of either side is compared: a run only one side has, a status that differs, a metric or a joint
    only one side has, or a figure finite on one side and not on the other each count as one beyond.
    """
    before = {tuple(r[:3]): r for r in old.get("runs", [])}
    after = {tuple(r[:3]): r for r in new.get("runs", [])}
    compared, beyond, worst = 0, 0, 0.0
    for key in before.keys() | after.keys():
        o, r = before.get(key), after.get(key)
        if o is None or r is None or o[3] != r[3]:
            beyond += 1
            continue
        for metric in o[4].keys() | r[4].keys():
            a_values, b_values = o[4].get(metric), r[4].get(metric)
            if a_values is None or b_values is None or len(a_values) != len(b_values):
                beyond += 1
                continue
            for a, b in zip(a_values, b_values, strict=True):
                finite = [x is not None and math.isfinite(x) for x in (a, b)]
                if not any(finite):
                    continue
                compared += 1
                if not all(finite):
                    beyond += 1
                    continue
                rel = abs(a - b) / max(abs(a), abs(b), 1e-300)
                worst = max(worst, rel)
                beyond += rel > TOLERANCE
    return compared, beyond, worst


def version_note(old: dict, new: dict) -> str | None:
    """A line saying that the committed data (``old``) and the bench (``new``) ran under other MuJoCo, NumPy
    or SciPy versions and how their figures agree (:func:`agreement`); None under the same versions."""
    a, b = old.get("versions"), new.get("versions")
    if a == b:
        return None

    def said(v: dict | None) -> str:
        return "versions not recorded" if v is None else ", ".join(f"{k} {x}" for k, x in v.items())

    compared, beyond, worst = agreement(old, new)
    verdict = "agree" if beyond == 0 else f"differ in {beyond} (beyond the tolerance)"
    return (
        f"note: the committed data ran under {said(a)}, the bench under {said(b)}: the same seeds give the same"
        f" numbers only within one set of versions, so the figures are compared within {tolerance_text()} relative:"
        f" of {compared} figures they {verdict}, the largest difference {worst:.2g}"
    )


def environment_note(data: dict) -> str | None:
    """A line saying that the committed data (``data``) ran under other MuJoCo, NumPy or SciPy versions than
    this environment's (``docs --committed``); None where they are the same or not recorded."""
    v, here = data.get("versions"), library_versions()
    if v is None or v == here:
        return None
    return (
        f"note: the committed data ran under {', '.join(f'{k} {x}' for k, x in v.items())}, this environment has"
        f" {', '.join(f'{k} {x}' for k, x in here.items())}: a bench here reproduces them within"
        f" {tolerance_text()} relative, not bit for bit"
    )
