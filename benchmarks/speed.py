"""Loop speed: simulated seconds per wall-clock second for each controller and robot.

    .venv/bin/python benchmarks/speed.py [SCENARIO ...]

Prints a table with the bare MuJoCo plant (zero torque) as the floor and, in
parentheses, each controller's speed as a fraction of it. `python -m nlhinf
bench` puts the same table in report.md.
"""

import sys

from nlhinf.design import make_design
from nlhinf.scenarios import load_scenario
from nlhinf.speed import format_speed, measure_speed

if __name__ == "__main__":
    names = sys.argv[1:] or ["two_link", "two_link_paper", "rm10_rule", "rm10_gearless"]
    results = {}
    for name in names:
        sc = load_scenario(name)
        results[name] = measure_speed(sc, make_design(sc), duration=0.5 if sc.control_rate > 1e4 else 2.0)
    print(format_speed(results))
