"""An independent check of the Drake ratio of docs/performance.md: Drake's fastest configuration built again,
apart from ``benchmarks/peer_drake.py``, and timed against the suite in alternating rounds.

    python3 -m venv /tmp/drakevenv && /tmp/drakevenv/bin/pip install drake numpy
    python benchmarks/peer_drake_check.py --drake-python /tmp/drakevenv/bin/python [--rounds 3] [--repeats 3]

Nothing here is shared with ``peer_drake.py``: the Drake side (``--side drake``, in a Python with only Drake and
numpy) builds the 2-link arm from Table I's nominal numbers typed in from the paper (links of 1 m and 3 kg,
centre of mass at 0.5 m, 0.2536 kg m² about the hinge axis, hinges about -y, gravity -z), a computed-torque PID of
its own gains (``Kp`` 100, ``Kd`` 20, ``Ki`` 50 per joint, the integral a rectangle sum at the control period, as
the suite's) as a discrete ``LinearSystem`` at 1 ms into ``InverseDynamics`` of the same plant, a
``ZeroOrderHold`` at 1 ms in front of a continuous ``MultibodyPlant`` integrated by fixed-step explicit Euler at
1 ms, a sine reference from Drake's ``Sine``, a step torque from a ``TrajectorySource`` and a logger of the state
at 1 ms (the suite's tape). The suite's side (``--side suite``, in this project's Python) runs the ``two_link``
scenario's linear PID one run at a time (``simulate``, seed 0) and batched (``simulate_batch``, 32 seeds, per
run). Each side reports simulated seconds per CPU second, best of ``--repeats``; the driver alternates the two
sides' processes ``--rounds`` times and prints each side's best and the ratios (the suite over Drake).

Drake's peaks are not the suite's (another reference, other gains): only the speed is compared, which depends
on the diagram and the integrator, not on the numbers in them.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

DURATION = 5.0  # s, the two_link scenario's
TS = 1e-3  # s, the control period and Drake's fixed step
BATCH = 32


def drake_speed(repeats: int) -> float:
    """Simulated seconds per CPU second of Drake's fastest configuration (module docstring), best of ``repeats``."""
    import numpy as np
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import MultibodyPlant
    from pydrake.multibody.tree import FixedOffsetFrame, RevoluteJoint, RotationalInertia, SpatialInertia
    from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
    from pydrake.systems.controllers import InverseDynamics
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import (
        LinearSystem,
        LogVectorOutput,
        Multiplexer,
        Sine,
        TrajectorySource,
        ZeroOrderHold,
    )
    from pydrake.trajectories import PiecewisePolynomial

    def arm() -> MultibodyPlant:
        plant = MultibodyPlant(time_step=0.0)
        inertia = SpatialInertia.MakeFromCentralInertia(3.0, [0.5, 0, 0], RotationalInertia(0.001, 0.2536, 0.2536))
        link1 = plant.AddRigidBody("link1", inertia)
        link2 = plant.AddRigidBody("link2", inertia)
        elbow = plant.AddFrame(FixedOffsetFrame("elbow", link1.body_frame(), RigidTransform([1.0, 0, 0])))
        axis = np.array([0.0, -1.0, 0.0])
        j1 = plant.AddJoint(RevoluteJoint("shoulder", plant.world_frame(), link1.body_frame(), axis))
        j2 = plant.AddJoint(RevoluteJoint("elbow", elbow, link2.body_frame(), axis))
        plant.AddJointActuator("shoulder", j1)
        plant.AddJointActuator("elbow", j2)
        plant.Finalize()
        return plant

    n = 2
    Kp, Kd, Ki = 100.0, 20.0, 50.0
    eye, zero = np.eye(n), np.zeros((n, n))
    # input u = [q, qd, q_r, qd_r, qdd_r]; state z = Ts sum e, e = q - q_r; output qdd_r - Kp e - Kd de - Ki z
    A = eye
    B = TS * np.hstack([eye, zero, -eye, zero, zero])
    C = -Ki * eye
    D = np.hstack([-Kp * eye, -Kd * eye, Kp * eye, Kd * eye, eye])
    best = 0.0
    for _ in range(repeats):
        builder = DiagramBuilder()
        plant = builder.AddSystem(arm())
        nominal = arm()  # the controller's own model (kept alive: InverseDynamics holds a pointer)
        inverse = builder.AddSystem(InverseDynamics(nominal))
        law = builder.AddSystem(LinearSystem(A, B, C, D, TS))
        reference = builder.AddSystem(Sine(np.full(n, 0.5), np.full(n, 2.0), np.zeros(n), n))
        mux = builder.AddSystem(Multiplexer([2 * n, n, n, n]))
        state = plant.get_state_output_port()
        builder.Connect(state, mux.get_input_port(0))
        for k in range(3):
            builder.Connect(reference.get_output_port(k), mux.get_input_port(k + 1))
        builder.Connect(mux.get_output_port(0), law.get_input_port())
        builder.Connect(state, inverse.get_input_port_estimated_state())
        builder.Connect(law.get_output_port(), inverse.get_input_port_desired_acceleration())
        hold = builder.AddSystem(ZeroOrderHold(TS, n))
        builder.Connect(inverse.get_output_port_generalized_force(), hold.get_input_port())
        builder.Connect(hold.get_output_port(), plant.get_actuation_input_port())
        step = PiecewisePolynomial.ZeroOrderHold([0.0, 2.0, DURATION + 1.0], np.array([[0, 0], [5, 2], [5, 2]]).T)
        disturbance = builder.AddSystem(TrajectorySource(step))
        builder.Connect(disturbance.get_output_port(), plant.get_applied_generalized_force_input_port())
        logger = LogVectorOutput(state, builder, TS)
        sim = Simulator(builder.Build())
        integrator = ResetIntegratorFromFlags(sim, "explicit_euler", TS)
        integrator.set_fixed_step_mode(True)
        sim.Initialize()
        t0 = time.process_time()
        sim.AdvanceTo(DURATION)
        best = max(best, DURATION / (time.process_time() - t0))
        log = logger.FindLog(sim.get_context())
        peak = np.abs(log.data()[:n] - 0.5 * np.sin(2.0 * log.sample_times())).max()
        if not peak < 0.05:  # 0.037 rad, at the start (qd_r(0) = 1 rad/s) and the step (NaN fails too)
            raise SystemExit(f"peer_drake_check: Drake's loop does not track ({peak:g} rad): the build is wrong")
    return best


def suite_speeds(repeats: int) -> dict[str, float]:
    """The suite's linear PID on ``two_link``: simulated seconds per CPU second, one run and batched (per run)."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from nlhinf.app.scenario_files import load_scenario
    from nlhinf.design.checked import prepare
    from nlhinf.loop.batch import simulate_batch
    from nlhinf.loop.sim import simulate

    scenario = load_scenario("two_link")
    if scenario.timing.duration != DURATION or scenario.timing.period != TS:
        raise SystemExit("peer_drake_check: two_link's duration or period is no longer this check's")
    design = prepare(scenario)[0]
    simulate(scenario=scenario, controller="pid", seed=0, design=design)  # the first call's set-up untimed
    one = batched = 0.0
    for _ in range(repeats):
        t0 = time.process_time()
        simulate(scenario=scenario, controller="pid", seed=0, design=design)
        one = max(one, DURATION / (time.process_time() - t0))
        t0 = time.process_time()
        simulate_batch(scenario=scenario, runs=[("pid", s) for s in range(BATCH)], design=design)
        batched = max(batched, DURATION * BATCH / (time.process_time() - t0))
    return {"one": one, "batched": batched}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--side", choices=("drake", "suite"), help="measure one side and print its JSON")
    parser.add_argument("--drake-python", default=sys.executable, help="a Python that imports pydrake")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    if args.rounds < 1 or args.repeats < 1:
        print("peer_drake_check: --rounds and --repeats must be at least 1", file=sys.stderr)
        return 2
    if args.side == "drake":
        print(json.dumps({"drake": drake_speed(args.repeats)}))
        return 0
    if args.side == "suite":
        print(json.dumps(suite_speeds(args.repeats)))
        return 0
    best: dict[str, float] = {}
    for _ in range(args.rounds):
        for python, side in ((sys.executable, "suite"), (args.drake_python, "drake")):
            command = [python, __file__, "--side", side, "--repeats", str(args.repeats)]
            done = subprocess.run(command, capture_output=True, text=True)
            if done.returncode:
                print(f"peer_drake_check: the {side} side failed: {done.stderr.strip()[-300:]}", file=sys.stderr)
                return 2
            for k, v in json.loads(done.stdout.splitlines()[-1]).items():
                best[k] = max(best.get(k, 0.0), v)
    print(f"sim s / CPU s, best of {args.rounds} rounds x {args.repeats}: " + ", ".join(
        f"{k} {v:.1f}" for k, v in best.items()
    ))  # fmt: skip
    print(f"suite over Drake's fastest: one run {best['one'] / best['drake']:.2f}x, "
          f"batched {best['batched'] / best['drake']:.2f}x")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
