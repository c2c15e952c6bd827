"""The floor of `make bench`: what its runs cost before any controller computes a torque.

    .venv/bin/python benchmarks/bench_floor.py [SCENARIO ...]

For each shipped scenario (or those named), the runs `make bench` makes of it
(its `[bench]` seeds, default 32, times the controllers that can be designed
and that it runs), the wall time one thread takes to step their bare plants
(zero torque, best of 3 over a 2 s stretch, scaled to the run's duration), and
the control periods its recordings hold (at most 1 kHz, as the recorder
strides faster loops). The speed issue's 2-minute target for `make bench` is
measured against this sum.
"""

import argparse

from nlhinf.control.controllers import CONTROLLERS
from nlhinf.design.checked import make_design
from nlhinf.io.cli import DEFAULT_SEEDS
from nlhinf.io.scenario_files import available_scenarios, load_scenario
from nlhinf.sweep.speed import bare_plant_speed

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("scenarios", nargs="*")
    args = ap.parse_args()
    total_s = total_periods = total_runs = 0
    print("| scenario | runs | bare plant (sim s / wall s) | its bare plants, one thread (s) | recorded periods |")
    print("|---|---|---|---|---|")
    for name in args.scenarios or available_scenarios():
        sc = load_scenario(name)
        design = make_design(sc)
        names = sc.bench.controllers or tuple(CONTROLLERS)
        runs = (sc.bench.seeds or DEFAULT_SEEDS) * sum(CONTROLLERS[c].undesignable(design) is None for c in names)
        speed = max(bare_plant_speed(sc, min(2.0, sc.timing.duration)) for _ in range(3))
        wall = runs * sc.timing.duration / speed
        periods = runs * round(sc.timing.duration * min(sc.timing.control_rate, 1000.0))
        total_s, total_periods, total_runs = total_s + wall, total_periods + periods, total_runs + runs
        print(f"| `{name}` | {runs} | {speed:.1f} | {wall:.1f} | {periods:,} |")
    print(f"| all | {total_runs} | | {total_s:.1f} | {total_periods:,} |")
