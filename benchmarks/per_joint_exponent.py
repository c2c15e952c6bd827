"""The per-joint rule's exponent p by runs: tracking of an arm under R = w^2 diag((m_min / m_i)^p).

    .venv/bin/python benchmarks/per_joint_exponent.py [ARM ...] [--p 0.5,0.75,1] [--seeds 4] [--json PATH]

For each shipped arm scenario named (default ``arm_ur5`` and ``arm_z1``) and
each exponent p: the shape ``s = joint_weight_scales(scenario, p)``, the
rule's ``w`` for it (``min_control_weight``, the scalar rule's sampled-data
target on the scenario's box: predicted stable for the linear PID, NL PD and
NL PID by construction) and the R it gives, written into a copy of the
scenario (``base = "arm_NAME"``, only ``[weights]`` changed, the refuse
policy relaxed to warn so that every variant runs); then
``python -m nlhinf compare COPY --seeds N`` on it. Printed per controller:
the median over seeds of the peak error of each joint and the worst joint's.
The shipped ``PER_JOINT_EXPONENT`` is the p whose worst joint is lowest
(``docs/design.md``, The per-joint control weight).
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import joint_weight_scales, make_design, min_control_weight, per_joint_weights

ROOT = Path(__file__).resolve().parent.parent


def variant(arm: str, p: float, folder: Path) -> tuple[Path, list[float], float]:
    """A copy of ``arm`` with the per-joint rule's R at exponent ``p``: its path, R and w."""
    sc = load_scenario(arm)
    scales = joint_weight_scales(sc, p)
    w = min_control_weight(sc, make_design(sc).bounds, scales)
    R = per_joint_weights(w, scales)
    tag = f"{arm}_p{p:g}".replace(".", "_")
    path = folder / f"{tag}.toml"
    path.write_text(
        f'base = "{arm}"\nname = "{tag}"\ndescription = "{arm}, per-joint R at p = {p:g}"\n\n'
        "[weights]\n"
        + "".join(f"{k} = {float(getattr(sc.weights, k)[0, 0])!r}\n" for k in ("Q1", "Q2", "Q3"))
        + f'R = {R!r}\n\n[stability]\naction = "warn"\n'
    )
    return path, R, w


def peak_errors(path: Path, seeds: int) -> dict[str, list[float]]:
    """``compare``'s median peak error per joint (rad) of each controller, and its diverged count last."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    done = subprocess.run(
        [sys.executable, "-m", "nlhinf", "compare", str(path), "--seeds", str(seeds), "--workers", "1"],
        cwd=ROOT, env=env, capture_output=True, text=True,
    )  # fmt: skip
    if done.returncode:
        raise SystemExit(f"compare {path.name}: {done.stderr.strip()[-500:]}")
    table = done.stdout.split("| peak_error (rad)", 1)[1].split("\n\n", 1)[0]
    rows = {}
    for line in table.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = [float(c.split()[0]) for c in cells[1:-1]] + [float(cells[-1])]
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("arms", nargs="*", default=["arm_ur5", "arm_z1"])
    parser.add_argument("--p", default="0.5,0.75,1", help="comma-separated exponents")
    parser.add_argument("--seeds", type=int, default=4)
    parser.add_argument("--json", type=Path)
    args = parser.parse_args()
    out = []
    with tempfile.TemporaryDirectory() as tmp:
        for arm in args.arms:
            for p in (float(x) for x in args.p.split(",")):
                path, R, w = variant(arm, p, Path(tmp))
                rows = peak_errors(path, args.seeds)
                print(f"{arm} p = {p:g}: w = {w:g}, R = {R}")
                for label, peaks in rows.items():
                    worst = max(peaks[:-1])
                    joint = peaks.index(worst) + 1
                    text = " ".join(f"{x:.3g}" for x in peaks[:-1])
                    print(f"  {label:11s} worst {worst:.3g} (joint {joint})  per joint {text}  diverged {peaks[-1]:g}")
                out.append({"arm": arm, "p": p, "w": w, "R": R, "peak_error": rows})
    if args.json:
        args.json.write_text(json.dumps({"seeds": args.seeds, "rows": out}, indent=2) + "\n")


if __name__ == "__main__":
    main()
