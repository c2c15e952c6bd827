"""nlhinf/app/warm.py: what ``make venv`` compiles is every kernel the loop calls, so no worker compiles one."""

import json
import subprocess
import sys

#: In a process of its own (numba's counters are per process): the sweep's shapes of a batch (every law, three
#: seeds, runs leaving the batch at a tracking limit, sensing noise and a delay, the RM-10's friction and gears,
#: a batch of one) after the warm, and every compiled kernel that had to be compiled rather than loaded.
_CHECK = """
import json
from numba.core.registry import CPUDispatcher
from nlhinf.app.scenario_files import load_scenario
from nlhinf.app.warm import WARM_SCENARIOS, short, warm_scenario
from nlhinf.control import kernels
from nlhinf.control.controllers import BUILTIN
from nlhinf.design.checked import make_design
from nlhinf.loop.batch import simulate_batch

scenarios = {name: short(load_scenario(name)) for name in WARM_SCENARIOS}
designs = {name: make_design(sc) for name, sc in scenarios.items()}
for name, sc in scenarios.items():
    warm_scenario(sc, designs[name])  # what warm() runs
compiled = {n: k for n, k in vars(kernels).items() if isinstance(k, CPUDispatcher)}
before = {n: len(k.stats.cache_misses) for n, k in compiled.items()}
for name, realism in (("two_link", dict(position_noise=1e-4, delay=1)), ("rm10", dict(velocity="difference"))):
    sc = scenarios[name]
    sc = sc.replace(timing=dict(duration=40 * sc.timing.period), realism=realism, limits=dict(max_error=2e-3))
    simulate_batch(scenario=sc, runs=[(c, s) for c in BUILTIN for s in (0, 1, 2)], design=designs[name])
    simulate_batch(scenario=sc, runs=[("rnlpid", 3)], design=designs[name])
print(json.dumps([sorted(compiled), sorted(n for n, k in compiled.items() if len(k.stats.cache_misses) > before[n])]))
"""


def test_after_the_warm_every_kernel_a_sweep_calls_is_loaded_from_the_cache_not_compiled():
    out = subprocess.run([sys.executable, "-c", _CHECK], capture_output=True, text=True, check=True).stdout
    names, compiled_again = json.loads(out)
    assert {"rnl_gains", "rnl_torque", "linear_pid", "computed_torque_pre", "computed_torque_post"} <= set(names)
    assert compiled_again == []
