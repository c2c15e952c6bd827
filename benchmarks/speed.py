"""Loop speed: simulated seconds per wall-clock second for each controller and robot.

    .venv/bin/python benchmarks/speed.py [SCENARIO ...] [--runs 32] [--repeats 3]

Prints two tables with the bare MuJoCo plant (zero torque, one mj_step call
at a time) as the floor and, in parentheses, each controller's speed as a
fraction of it: one run at a time (a batch of one, as `nlhinf run` runs it), and
the lockstep batched loop of the sweeps with --runs seeds of one controller
advanced together (per run). Each figure is the best of --repeats, the floor
measured between the runs in the same process. `python -m nlhinf bench`
puts a shorter measurement of both in report.md.
"""

import argparse

from nlhinf.app.scenario_files import load_scenario
from nlhinf.design.checked import make_design
from nlhinf.sweep.speed import format_speed, measure_batch_speed, measure_speed

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("scenarios", nargs="*", default=["two_link", "two_link_paper", "rm10_rule", "rm10_gearless"])
    ap.add_argument("--runs", type=int, default=32)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    single, batched = {}, {}
    for name in args.scenarios:
        sc = load_scenario(name)
        design = make_design(sc)
        fast = sc.timing.control_rate > 1e4
        single[name] = measure_speed(sc, design, duration=0.5 if fast else 2.0, repeats=args.repeats)
        batched[name] = measure_batch_speed(
            sc, design, duration=0.2 if fast else 2.0, runs=args.runs, repeats=args.repeats
        )
    print("One run at a time:\n")
    print(format_speed(single))
    print(f"\nBatched, {args.runs} runs of each controller together (per run):\n")
    print(format_speed(batched))
