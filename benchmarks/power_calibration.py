"""How well the verdict table's power and its interval do on samples whose true power is known.

For three shapes of log-ratio (normal, skewed, heavy-tailed), each moved so that its median is the
paper's 0.35, the true power of the rule at 32 seeds is taken from a large draw of the population
(20000 samples); then ``--samples`` samples of 32 seeds are drawn, and for each the bootstrap power and
its percentile interval (nlhinf.analysis.statistics) are computed as the report computes them. Printed:
the true power, the mean estimate, and how often the interval holds the true power (it should be at
least 0.95). Fixed seeds: the output is the same on every run.

    python benchmarks/power_calibration.py               # 200 samples per shape (about a minute)
    python benchmarks/power_calibration.py --samples 50
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from nlhinf.analysis.statistics import bootstrap_power, order_statistic_rank, power_interval, ratio_band

PAPER, MARGIN, SEEDS = 0.35, 0.30, 32

SHAPES = {
    "normal (sd 0.32)": lambda rng, m: rng.normal(math.log(0.45), 0.32, m),
    "skewed (0.2 gamma(2))": lambda rng, m: 0.2 * rng.gamma(2.0, 1.0, m),
    "heavy-tailed (0.25 t3)": lambda rng, m: 0.25 * rng.standard_t(3, m),
}


def true_power(logs, rng: np.random.Generator, samples: int = 20000) -> float:
    """The rule's power at SEEDS seeds for the population ``logs`` moved to the paper's figure."""
    x = logs - np.median(logs) + math.log(PAPER)
    k, _ = order_statistic_rank(SEEDS)
    s = np.sort(x[rng.integers(0, len(x), (samples, SEEDS))], axis=1)
    a, b = ratio_band(PAPER, MARGIN)
    return float(np.mean((a <= np.exp(s[:, k - 1])) & (np.exp(s[:, SEEDS - k]) <= b)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200)
    args = parser.parse_args()
    rng = np.random.default_rng(7)
    for name, draw in SHAPES.items():
        truth = true_power(draw(rng, 4_000_000), rng)
        estimates, held = [], 0
        for i in range(args.samples):
            r = np.exp(draw(rng, SEEDS))
            low, high = power_interval(r, PAPER, MARGIN, seed=1000 + i)
            estimates.append(bootstrap_power(r, PAPER, MARGIN, seed=1000 + i))
            held += low <= truth <= high
        print(
            f"{name:24s} true power {truth:.3f}, mean estimate {np.mean(estimates):.3f}, "
            f"interval holds it in {held / args.samples:.2f} of {args.samples} samples"
        )


if __name__ == "__main__":
    main()
