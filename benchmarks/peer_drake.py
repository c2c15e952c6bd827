"""The 2-link linear PID in Drake and in this suite: peak errors and throughput side by side, in one process.

    pip install drake            # or: pip install '.[peer]'
    python benchmarks/peer_drake.py [--seeds 3] [--repeats 3] [--json PATH]

Drake (pydrake's ``MultibodyPlant``, continuous, integrated by its default
error-controlled RK3 at a tight accuracy) carries the perturbed plant of each
seed, built from the same parameters as this suite's MuJoCo plant (masses,
centres of mass, principal inertias and the elbow's offset, read from the
compiled MuJoCo model). The controller is the linear PID of the suite, written
again on Drake: a 1 kHz discrete system holding ``tau = Mhat (qdd_r - K x) +
Chat qd - tau_g_hat`` between samples, with ``Mhat``, ``Chat qd`` and the
gravity from a second ``MultibodyPlant`` of the nominal parameters, the
suite's constant gain K, and the integral ``z_k = Ts sum_{j<k} e_j``. The
scenario's step torques enter as an applied generalized force held from the
sample at or after their start, as in the suite.

The peak errors must agree to the integrators' accuracy (MuJoCo's fixed-step
RK4 at 1 ms against Drake's RK3 at ``--accuracy``); throughput is simulated
seconds per CPU second of this process (``--clock wall``: per wall second), best of ``--repeats``,
both measured here.

Throughput is then set side by side, in alternating rounds, for the ways each tool would run such a
sweep: the suite one run at a time (``nlhinf run``) and with its batched loop
(``--batch`` seeds of the linear PID together, as ``nlhinf bench`` runs
them), and Drake with the Python controller above and in the C++ configurations of
:data:`VARIANTS` (the suite's law as a discrete ``LinearSystem``, or Drake's
``PidController`` with the suite's full K, into ``InverseDynamics`` of the nominal plant; a
discrete plant at the control period, which samples its input each step, or a continuous one
behind a ``ZeroOrderHold`` under fixed-step explicit Euler, RK2, or RK3 at the loosest accuracy
within :data:`EQUAL_PEAKS`), every row with its peak error and its difference from the suite's.
:func:`choose` names Drake's fastest (the fastest row of the suite's law, at any accuracy) and
Drake at equal accuracy (the fastest whose peaks come within :data:`EQUAL_PEAKS`, relative, of
the suite's RK4); beside the bare
MuJoCo plant of seed 0 (zero torque, one ``mj_step`` call at a time: the
most the suite's loop could reach), and beside that plant with, each control
period, the MuJoCo calls one evaluation of the linear PID's nominal model
makes (M, C qd and G on a second ``MjData`` at the plant's state, copied in
by slice assignment; no other numpy): the least work any computed-torque loop
in Python that makes one MuJoCo call at a time can do; and the batched
loop's counterpart, per run: the ``--batch`` plants in one ``mujoco.rollout``
call per period, as that loop steps them, with one evaluation of the stacked
nominal model for all of them. ``--json`` also writes both tables, the choice, the load average and the
versions of Python, MuJoCo, numpy and Drake.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import sys
import time
from pathlib import Path

import mujoco
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from nlhinf.app.scenario_files import load_scenario
from nlhinf.control.controllers import CONTROLLERS  # noqa: E402
from nlhinf.design.checked import prepare  # noqa: E402
from nlhinf.errors import ModelError, ScenarioError
from nlhinf.loop.batch import simulate_batch  # noqa: E402
from nlhinf.loop.sim import simulate  # noqa: E402
from nlhinf.model.dynamics import NominalModel  # noqa: E402

#: The clocks of ``--clock``: CPU seconds of this process (the default: on a shared machine the other
#: processes' load leaves them nearly alone, the tools then compared by the work they do) or wall seconds.
CLOCKS = {"cpu": time.process_time, "wall": time.perf_counter}
_clock = [CLOCKS["cpu"]]


def clock() -> float:
    """Seconds of the clock ``--clock`` chose (:data:`CLOCKS`; CPU seconds unless told)."""
    return _clock[0]()


def bare_speed(scenario, duration: float) -> float:
    """Simulated s per second of :func:`clock` of seed 0's plant stepped with zero torque (the suite's ceiling;
    :func:`nlhinf.sweep.speed.bare_plant_speed`'s loop on this script's clock)."""
    plant = scenario.plant(0)
    m, d, step = plant.model, plant.data, mujoco.mj_step
    steps = int(round(duration / m.opt.timestep))
    t0 = clock()
    for _ in range(steps):
        step(m, d)
    return duration / (clock() - t0)


#: The row of the bare plant in :func:`throughput` (no controller, so no peak error).
BARE = "MuJoCo bare plant of seed 0, zero torque (the suite's ceiling)"
#: The row of the bare plant plus the nominal model's MuJoCo calls of one controller evaluation per period.
FLOOR = "MuJoCo bare plant + the nominal model's MuJoCo calls per period (the linear PID's least work, no numpy)"
#: The batched loop's counterpart of FLOOR, per run; its label names the batch size.
BATCH_FLOOR = (
    "MuJoCo bare plants of seeds 0..{last} in one mujoco.rollout call per period + the stacked nominal model's"
    " MuJoCo calls, per run (the batched linear PID's least work)"
)


def drake_arm(model, time_step: float = 0.0, approximation: str | None = None):
    """A Drake MultibodyPlant of the 2-link arm with the inertial parameters of the MuJoCo ``model``, discrete at
    ``time_step`` (0: continuous) with the ``DiscreteContactApproximation`` named ``approximation`` (None: the
    plant's default; the arm has no contact, so every one is the same model)."""
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlant
    from pydrake.multibody.tree import FixedOffsetFrame, RevoluteJoint, RotationalInertia, SpatialInertia

    plant = MultibodyPlant(time_step)
    if approximation is not None:
        plant.set_discrete_contact_approximation(getattr(DiscreteContactApproximation, approximation))
    links = []
    for name in ("link1", "link2"):
        b = model.body(name)
        # MuJoCo's body frame carries the principal axes at ipos with identity iquat here (checked)
        if not np.allclose(b.iquat, [1, 0, 0, 0]):
            raise ValueError(f"{name}: inertia axes not aligned with the body frame")
        inertia = SpatialInertia.MakeFromCentralInertia(
            float(b.mass[0]), np.array(b.ipos), RotationalInertia(*map(float, b.inertia))
        )
        links.append(plant.AddRigidBody(name, inertia))
    axis = np.array([0.0, -1.0, 0.0])
    shoulder = plant.AddJoint(RevoluteJoint("shoulder", plant.world_frame(), links[0].body_frame(), axis))
    offset = plant.AddFrame(
        FixedOffsetFrame("elbow_parent", links[0].body_frame(), RigidTransform(np.array(model.body("link2").pos)))
    )
    elbow = plant.AddJoint(RevoluteJoint("elbow", offset, links[1].body_frame(), axis))
    plant.AddJointActuator("shoulder", shoulder)
    plant.AddJointActuator("elbow", elbow)
    plant.mutable_gravity_field().set_gravity_vector(np.array(model.opt.gravity))
    plant.Finalize()
    return plant


def drake_run(scenario, design, seed: int, accuracy: float):
    """Simulate the linear PID on seed's plant in Drake; returns (q at the control instants (N, 2), s of clock())."""
    from pydrake.systems.analysis import Simulator
    from pydrake.systems.framework import DiagramBuilder, LeafSystem

    plant_model = scenario.plant(seed).model
    nominal_model = scenario.plant_from_factors({}).model
    Ts, N = scenario.timing.period, scenario.timing.steps
    K = CONTROLLERS["pid"](NominalModel.from_robot(scenario.robot), design).K
    events = sorted((d.start, d.joint, d.torque) for d in scenario.disturbances)

    nominal = drake_arm(nominal_model)
    nominal_context = nominal.CreateDefaultContext()

    class LinearPID(LeafSystem):
        """The suite's linear PID, sampled at 1 kHz, with the scenario's step torques beside it."""

        def __init__(self):
            super().__init__()
            self.state_in = self.DeclareVectorInputPort("x", 4)
            # discrete state: [tau (2), z (2), disturbance (2)]
            self.DeclareDiscreteState(6)
            self.DeclarePeriodicDiscreteUpdateEvent(Ts, 0.0, self.update)
            self.DeclareVectorOutputPort(
                "tau", 2, lambda c, o: o.SetFromVector(c.get_discrete_state_vector().value()[:2])
            )
            self.DeclareVectorOutputPort(
                "dist", 2, lambda c, o: o.SetFromVector(c.get_discrete_state_vector().value()[4:])
            )
            self.log = []

        @staticmethod
        def _held(context):
            return context.get_discrete_state_vector().value()

        def update(self, context, state):
            t = context.get_time()
            x = self.state_in.Eval(context)
            q, v = x[:2], x[2:]
            self.log.append(q.copy())
            q_r, qd_r, qdd_r = (a[0] for a in scenario.reference.sample(np.array([t])))
            old = context.get_discrete_state_vector().value()
            z = old[2:4]
            err = np.concatenate([v - qd_r, q - q_r, z])
            a = qdd_r - K @ err
            nominal.SetPositionsAndVelocities(nominal_context, np.concatenate([q, v]))
            M = nominal.CalcMassMatrix(nominal_context)
            Cv = nominal.CalcBiasTerm(nominal_context)
            tau_g = nominal.CalcGravityGeneralizedForces(nominal_context)
            tau = M @ a + Cv - tau_g
            dist = np.zeros(2)
            for start, joint, torque in events:
                if t >= start - 0.5 * Ts / scenario.timing.physics_substeps:
                    dist[joint] += torque
            new = np.concatenate([tau, z + Ts * (q - q_r), dist])
            state.get_mutable_vector().SetFromVector(new)

    builder = DiagramBuilder()
    plant = builder.AddSystem(drake_arm(plant_model))
    ctrl = builder.AddSystem(LinearPID())
    builder.Connect(plant.get_state_output_port(), ctrl.state_in)
    builder.Connect(ctrl.GetOutputPort("tau"), plant.get_actuation_input_port())
    builder.Connect(ctrl.GetOutputPort("dist"), plant.get_applied_generalized_force_input_port())
    diagram = builder.Build()
    sim = Simulator(diagram)
    sim.get_mutable_integrator().set_target_accuracy(accuracy)
    sim.Initialize()
    t0 = clock()
    sim.AdvanceTo((N - 1) * Ts + 0.5 * Ts)
    wall = clock() - t0
    q = np.array(ctrl.log[:N])
    return q, wall


def _pid_gains(K: np.ndarray, n: int) -> tuple[np.ndarray, ...]:
    """The suite's full gain ``K`` (on ``(e_dot, e, int e)``) as a Drake ``PidController``'s projections and
    gains: ``(P_x, P_y, kp, ki, kd)``.

    A PidController's gains are per coordinate (diagonal), and the suite's K is not. So the controller sees
    three copies of ``(q, v)`` (``P_x``, 6n x 2n): the first copy with unit P gain gives ``q_d - q``, the second
    with unit D gain ``v_d - v``, the third with unit I gain the integral of ``q_d - q``; ``P_y = [Kp Kd Ki]``
    mixes them into ``-K x``, to the bit the suite's law but for the integral (continuous here, the rectangle
    sum ``Ts sum_{j<k} e_j`` in the suite)."""
    eye, zero, one, none = np.eye(n), np.zeros((n, n)), np.ones(n), np.zeros(n)
    P_x = np.vstack([np.hstack([eye, zero])] * 3 + [np.hstack([zero, eye])] * 3)
    P_y = np.hstack([K[:, n : 2 * n], K[:, :n], K[:, 2 * n :]])
    kp, kd, ki = (np.concatenate([one if i == k else none for i in range(3)]) for k in range(3))
    return P_x, P_y, kp, ki, kd


def _linear_law(K: np.ndarray, n: int, period: float) -> tuple[np.ndarray, ...]:
    """The suite's linear PID as the matrices ``(A, B, C, D)`` of a discrete Drake ``LinearSystem`` at the
    control period: state the integral ``z``, input ``u = (q, v, q_r, qd_r, qdd_r)``, output the desired
    acceleration ``a = qdd_r - K (v - qd_r, q - q_r, z)`` (``D u + C z``), and ``z_{k+1} = z_k + Ts (q_k -
    q_r,k)`` (``A z + B u``): the sample at step k sums e up to k - 1, as the suite's law does."""
    eye, zero = np.eye(n), np.zeros((n, n))
    K_ed, K_e, K_z = K[:, :n], K[:, n : 2 * n], K[:, 2 * n :]
    B = period * np.hstack([eye, zero, -eye, zero, zero])
    D = np.hstack([-K_e, -K_ed, K_e, K_ed, eye])
    return eye.copy(), B, -K_z, D


@dataclasses.dataclass(frozen=True)
class Variant:
    """One C++ configuration of the linear PID in Drake (:func:`drake_cpp_run`), all into ``InverseDynamics``
    of the nominal plant (``tau = Mhat a + Chat qd - tau_g_hat``).

    ``law``: ``"linear"``, a discrete ``LinearSystem`` at the control period (:func:`_linear_law`, the suite's
    law exactly) or ``"pid"``, a ``PidController`` (:func:`_pid_gains`, its integral continuous) beside the
    reference acceleration. ``discrete``: the plant a discrete MultibodyPlant at the control period (which
    samples its input each step) with ``approximation`` (a ``DiscreteContactApproximation`` name; None: its
    default), else continuous; ``scheme`` integrates the continuous states (the plant's, the PidController's
    integral; None: Drake's default) at ``accuracy`` (None: fixed steps of the control period).
    ``hold``: a ``ZeroOrderHold`` at the control period in front of the plant. ``same_law``: the suite's
    sampled law (a candidate for Drake's fastest and its equal-accuracy row), or not (shown only)."""

    label: str
    law: str = "linear"
    discrete: bool = False
    hold: bool = True
    scheme: str | None = None
    accuracy: float | None = None
    approximation: str | None = None
    same_law: bool = True


#: The configurations measured. A discrete plant needs no hold (it samples its input each step); with one it
#: reads the hold's previous sample at each update, one period late. Without a hold a continuous plant sees a
#: torque that moves within the period: the law in continuous time, not the sampled one.
VARIANTS = (
    Variant(
        "C++ LinearSystem (the suite's law) + InverseDynamics, discrete plant (its default approximation), no hold",
        discrete=True,
        hold=False,
    ),
    Variant(
        "C++ LinearSystem + InverseDynamics, discrete plant (TAMSI), no hold",
        discrete=True,
        hold=False,
        approximation="kTamsi",
    ),
    Variant(
        "C++ PidController (the suite's K; its integral under Drake's default RK3) + InverseDynamics, discrete"
        " plant, no hold",
        law="pid",
        discrete=True,
        hold=False,
    ),
    Variant(
        "C++ PidController (its integral under fixed-step explicit Euler: the suite's rectangle sum) +"
        " InverseDynamics, discrete plant, no hold",
        law="pid",
        discrete=True,
        hold=False,
        scheme="explicit_euler",
    ),
    Variant(
        "C++ LinearSystem + InverseDynamics + ZeroOrderHold, discrete plant (the hold makes it one period late:"
        " another law)",
        discrete=True,
        same_law=False,
    ),
    Variant(
        "C++ LinearSystem + InverseDynamics + ZeroOrderHold, continuous plant, explicit Euler, fixed 1-period steps",
        scheme="explicit_euler",
    ),
    Variant(
        "C++ LinearSystem + InverseDynamics + ZeroOrderHold, continuous plant, RK2, fixed 1-period steps",
        scheme="runge_kutta2",
    ),
    Variant(
        "C++ PidController + InverseDynamics, continuous plant, no hold (the law in continuous time), RK3 at"
        " accuracy 1e-09",
        law="pid",
        hold=False,
        scheme="runge_kutta3",
        accuracy=1e-9,
        same_law=False,
    ),
)
#: The error-controlled RK3 row, its label formatted with the loosest accuracy found by :func:`equal_accuracy`.
RK3 = "C++ LinearSystem + InverseDynamics + ZeroOrderHold, continuous plant, RK3 at accuracy {accuracy:g}"


def _law_output(builder, state, K, scenario, law: str):
    """Add the law of ``law`` (:class:`Variant`) fed by the plant's ``state`` port and the reference; its
    desired-acceleration output port."""
    from pydrake.systems.controllers import PidController
    from pydrake.systems.primitives import Adder, LinearSystem, Multiplexer, TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    Ts, N, n = scenario.timing.period, scenario.timing.steps, scenario.robot.n
    t = np.arange(N + 1) * Ts
    q_r, qd_r, qdd_r = scenario.reference.sample(t)

    def source(values):
        return builder.AddSystem(TrajectorySource(PiecewisePolynomial.FirstOrderHold(t, values))).get_output_port()

    if law == "linear":
        linear = builder.AddSystem(LinearSystem(*_linear_law(K, n, Ts), Ts))
        inputs = builder.AddSystem(Multiplexer([2 * n, 3 * n]))
        builder.Connect(state, inputs.get_input_port(0))
        builder.Connect(source(np.vstack([q_r.T, qd_r.T, qdd_r.T])), inputs.get_input_port(1))
        builder.Connect(inputs.get_output_port(0), linear.get_input_port())
        return linear.get_output_port()
    pid = builder.AddSystem(PidController(*_pid_gains(K, n)))
    accel = builder.AddSystem(Adder(2, n))
    builder.Connect(state, pid.get_input_port_estimated_state())
    builder.Connect(source(np.vstack([q_r.T] * 3 + [qd_r.T] * 3)), pid.get_input_port_desired_state())
    builder.Connect(pid.get_output_port_control(), accel.get_input_port(0))
    builder.Connect(source(qdd_r.T), accel.get_input_port(1))
    return accel.get_output_port()


def _steps_output(builder, scenario):
    """Add the scenario's step torques as a source, each from the first physics step at or after its start
    (the suite's rule, ``t >= start - h / 2``); its output port."""
    from pydrake.systems.primitives import TrajectorySource
    from pydrake.trajectories import PiecewisePolynomial

    h, n = scenario.timing.period / scenario.timing.physics_substeps, scenario.robot.n
    applied = [(np.ceil((d.start - 0.5 * h) / h) * h, d) for d in scenario.disturbances]
    starts = sorted({0.0, *(a for a, _ in applied), scenario.timing.duration + 1.0})
    values = [[sum(d.torque for a, d in applied if a <= s and d.joint == j) for j in range(n)] for s in starts]
    source = TrajectorySource(PiecewisePolynomial.ZeroOrderHold(starts, np.array(values).T))
    return builder.AddSystem(source).get_output_port()


def drake_cpp_run(scenario, design, seed: int, variant: Variant):
    """The linear PID on seed's plant in Drake's C++ systems as ``variant`` says, the reference and step
    torques as trajectory sources; returns (peak |e| per joint at the control instants, rad; seconds of clock())."""
    from pydrake.systems.analysis import ResetIntegratorFromFlags, Simulator
    from pydrake.systems.controllers import InverseDynamics
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import LogVectorOutput, ZeroOrderHold

    Ts, N, n = scenario.timing.period, scenario.timing.steps, scenario.robot.n
    K = CONTROLLERS["pid"](NominalModel.from_robot(scenario.robot), design).K
    builder = DiagramBuilder()
    model = scenario.plant(seed).model
    plant = builder.AddSystem(drake_arm(model, Ts if variant.discrete else 0.0, variant.approximation))
    nominal = drake_arm(scenario.plant_from_factors({}).model)  # kept alive here: InverseDynamics holds a pointer
    inverse = builder.AddSystem(InverseDynamics(nominal))  # its default mode: kInverseDynamics
    state = plant.get_state_output_port()
    builder.Connect(state, inverse.get_input_port_estimated_state())
    builder.Connect(
        _law_output(builder, state, K, scenario, variant.law), inverse.get_input_port_desired_acceleration()
    )
    torque = inverse.get_output_port_generalized_force()
    if variant.hold:
        hold = builder.AddSystem(ZeroOrderHold(Ts, n))
        builder.Connect(torque, hold.get_input_port())
        torque = hold.get_output_port()
    builder.Connect(torque, plant.get_actuation_input_port())
    builder.Connect(_steps_output(builder, scenario), plant.get_applied_generalized_force_input_port())
    logger = LogVectorOutput(state, builder, Ts)
    sim = Simulator(builder.Build())
    if variant.scheme is not None:  # on a discrete plant, the PidController's integral
        integrator = ResetIntegratorFromFlags(sim, variant.scheme, Ts)
        if variant.accuracy is None:
            integrator.set_fixed_step_mode(True)
        else:
            integrator.set_target_accuracy(variant.accuracy)
    sim.Initialize()
    t0 = clock()
    sim.AdvanceTo((N - 1) * Ts + 0.5 * Ts)
    wall = clock() - t0
    q = logger.FindLog(sim.get_context()).data()[:n, :N].T
    q_r = scenario.reference.sample(np.arange(N) * Ts)[0]
    return np.abs(q - q_r).max(axis=0), wall


#: How close a Drake configuration's peaks must come to the suite's RK4 ones (relative) to count as its equal.
EQUAL_PEAKS = 1e-3


def relative(peak: np.ndarray, suite_peak: np.ndarray) -> float:
    """The largest relative difference of ``peak`` from the suite's ``suite_peak``, over the joints."""
    return float(np.max(np.abs(peak - suite_peak) / suite_peak))


def equal_accuracy(scenario, design, suite_peak: np.ndarray) -> Variant:
    """The :data:`RK3` row at the loosest accuracy (a power of ten, 1e-1 to 1e-10) at which seed 0's peaks
    come within :data:`EQUAL_PEAKS` (relative) of the suite's ``suite_peak``; the tightest tried if none does."""
    for exponent in range(1, 11):
        variant = Variant(RK3.format(accuracy=10.0**-exponent), scheme="runge_kutta3", accuracy=10.0**-exponent)
        peak, _ = drake_cpp_run(scenario, design, 0, variant)
        if relative(peak, suite_peak) <= EQUAL_PEAKS:
            break
    return variant


def floor_speed(scenario, duration: float) -> float:
    """Simulated s per :func:`clock` s of seed 0's plant, zero torque, with the nominal model evaluated each period.

    Per control period: the plant's state copied into a second ``MjData`` of the nominal model (numpy slice
    assignment, as the loop must), then the MuJoCo calls of one evaluation of the linear PID's model
    (:meth:`nlhinf.model.dynamics.StackedDynamics.evaluate` without C: kinematics, centres of mass and the
    composite inertias for M(q), ``mj_fwdVelocity`` for the bias ``C(q, qd) qd + G(q)``), then the plant's
    ``mj_step`` substeps. Nothing else: no control law, no reference, no recording.
    """
    plant = scenario.plant(0)
    m, d = plant.model, plant.data
    nominal = NominalModel.from_robot(scenario.robot)
    nm, nd = nominal.model, mujoco.MjData(nominal.model)
    substeps = int(round(scenario.timing.period / m.opt.timestep))
    periods = int(round(duration / scenario.timing.period))
    # local names: a lookup of mujoco.NAME per call costs about as much as a small stage
    step, kinematics, com_pos, crb, fwd_velocity = (
        mujoco.mj_step,
        mujoco.mj_kinematics,
        mujoco.mj_comPos,
        mujoco.mj_crb,
        mujoco.mj_fwdVelocity,
    )
    qpos, qvel, nqpos, nqvel = d.qpos, d.qvel, nd.qpos, nd.qvel
    t0 = clock()
    for _ in range(periods):
        nqpos[:] = qpos
        nqvel[:] = qvel
        kinematics(nm, nd)
        com_pos(nm, nd)
        crb(nm, nd)
        fwd_velocity(nm, nd)
        for _ in range(substeps):
            step(m, d)
    return periods * scenario.timing.period / (clock() - t0)


def batch_floor_speed(scenario, duration: float, batch: int) -> float:
    """Simulated s per :func:`clock` s per run of seeds 0 .. batch - 1's plants, zero torque, stepped as the batched
    loop steps constraint-free plants (one ``mujoco.rollout`` call per period from a state array), with one
    evaluation of the stacked nominal model per period (:class:`nlhinf.model.dynamics.StackedDynamics`: the
    states copied into its rows by slice assignment, then the calls of :func:`floor_speed` once for all runs).
    """
    import mujoco.rollout

    plants = [scenario.plant(s) for s in range(batch)]
    models, n = [p.model for p in plants], scenario.robot.n
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    control_spec = int(mujoco.mjtState.mjSTATE_CTRL) | int(mujoco.mjtState.mjSTATE_QFRC_APPLIED)
    states = np.zeros((batch, mujoco.mj_stateSize(models[0], full)))
    for p, row in zip(plants, states):
        mujoco.mj_getState(p.model, p.data, row, full)
    substeps = int(round(scenario.timing.period / models[0].opt.timestep))
    control = np.zeros((batch, substeps, mujoco.mj_stateSize(models[0], control_spec)))
    out = np.zeros((batch, substeps, states.shape[1]))
    stacked = NominalModel.from_robot(scenario.robot).stacked(batch)
    nm, nd = stacked.model, stacked.data
    pos, vel = nd.qpos.reshape(batch, n), nd.qvel.reshape(batch, n)
    kinematics, com_pos, crb, fwd_velocity = (
        mujoco.mj_kinematics,
        mujoco.mj_comPos,
        mujoco.mj_crb,
        mujoco.mj_fwdVelocity,
    )
    periods = int(round(duration / scenario.timing.period))
    pool, scratch = mujoco.rollout.Rollout(nthread=0), [mujoco.MjData(models[0])]
    try:
        t0 = clock()
        for _ in range(periods):
            pos[...] = states[:, 1 : 1 + n]
            vel[...] = states[:, 1 + n : 1 + 2 * n]
            kinematics(nm, nd)
            com_pos(nm, nd)
            crb(nm, nd)
            fwd_velocity(nm, nd)
            pool.rollout(
                models, scratch, states, control, control_spec=control_spec, skip_checks=True, nstep=substeps, state=out
            )
            states[...] = out[:, -1]
        wall = clock() - t0
    finally:
        pool.close()
    return periods * scenario.timing.period * batch / wall


#: The labels of the suite's rows and of the Python controller's.
SINGLE = "suite, one run (nlhinf run)"
BATCHED = "suite, batched ({batch} seeds together, per run; nlhinf bench)"
LEAF = "Drake, the same linear PID as a Python LeafSystem"


def throughput(scenario, design, args) -> list[dict]:
    """Each way to run the linear PID on seed 0 (the batch: seeds 0 .. args.batch - 1), in alternating rounds,
    the speed the best of ``args.repeats``: dicts of ``how``, ``kind`` (:func:`choose`'s), ``peak`` (|e| per
    joint, rad; None for the bare plants), ``rel`` (:func:`relative` to the suite's one run) and ``speed``
    (simulated s per second of :func:`clock` per run); the suite's two first, the bare plant and its floors last."""
    duration = scenario.timing.duration
    runs = [("pid", s) for s in range(args.batch)]
    suite_peak = np.abs(simulate(scenario=scenario, controller="pid", seed=0, design=design).e).max(axis=0)
    variants = [*VARIANTS, equal_accuracy(scenario, design, suite_peak)]
    batched, batch_floor = BATCHED.format(batch=args.batch), BATCH_FLOOR.format(last=args.batch - 1)
    best, peaks = {}, {}
    for _ in range(args.repeats):
        walls = {}
        t0 = clock()
        tape = simulate(scenario=scenario, controller="pid", seed=0, design=design)
        walls[SINGLE], peaks[SINGLE] = clock() - t0, np.abs(tape.e).max(axis=0)
        t0 = clock()
        tapes = simulate_batch(scenario=scenario, runs=runs, design=design)
        walls[batched], peaks[batched] = (clock() - t0) / args.batch, np.abs(tapes[0].e).max(axis=0)
        q, walls[LEAF] = drake_run(scenario, design, 0, args.accuracy)
        peaks[LEAF] = np.abs(q - tape.q_r).max(axis=0)
        for variant in variants:
            peaks[variant.label], walls[variant.label] = drake_cpp_run(scenario, design, 0, variant)
        walls[BARE], peaks[BARE] = duration / bare_speed(scenario, duration), None
        walls[FLOOR], peaks[FLOOR] = duration / floor_speed(scenario, duration), None
        walls[batch_floor], peaks[batch_floor] = duration / batch_floor_speed(scenario, duration, args.batch), None
        for k, w in walls.items():
            best[k] = max(best.get(k, 0.0), duration / w)
    kinds = {SINGLE: "suite_single", batched: "suite_batched", LEAF: "drake", BARE: "bare", FLOOR: "floor"}
    kinds.update(
        {batch_floor: "floor_batched"}, **{v.label: "drake" if v.same_law else "drake_other" for v in variants}
    )
    return [
        dict(
            how=how,
            kind=kinds[how],
            peak=None if peaks[how] is None else peaks[how].tolist(),
            rel=None if peaks[how] is None else relative(peaks[how], suite_peak),
            speed=speed,
        )
        for how, speed in best.items()
    ]


def choose(rows: list[dict], equal_peaks: float = EQUAL_PEAKS) -> dict:
    """Drake's fastest (the fastest row of kind ``drake``, the suite's sampled law in Drake at any accuracy) and
    its equal-accuracy row (the fastest of those whose ``rel`` is at most ``equal_peaks``; None if none):
    ``dict(fastest=how, equal_accuracy=how or None)``. Rows of kind ``drake_other`` (another law) are neither."""
    drake = [r for r in rows if r["kind"] == "drake"]
    equal = [r for r in drake if r["rel"] <= equal_peaks]
    return dict(
        fastest=max(drake, key=lambda r: r["speed"])["how"],
        equal_accuracy=max(equal, key=lambda r: r["speed"])["how"] if equal else None,
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="two_link")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--accuracy", type=float, default=1e-9, help="Drake's integrator target accuracy")
    parser.add_argument("--batch", type=int, default=32, help="seeds the suite's batched loop runs together")
    parser.add_argument("--json", default=None, help="also write both tables here")
    parser.add_argument("--clock", choices=sorted(CLOCKS), default="cpu", help="the seconds speeds are per")
    args = parser.parse_args(argv)
    try:
        import pydrake  # noqa: F401
    except ImportError:
        print("peer_drake: needs Drake (pydrake cannot be imported): pip install drake", file=sys.stderr)
        return 2
    try:
        scenario = load_scenario(args.scenario)
    except (ScenarioError, ModelError) as exc:
        print(f"peer_drake: {exc}", file=sys.stderr)
        return 2
    if args.seeds < 1 or args.repeats < 1 or args.batch < 1 or not 0 < args.accuracy < 1:
        print(
            "peer_drake: --seeds, --repeats and --batch must be at least 1, --accuracy within (0, 1)", file=sys.stderr
        )
        return 2
    if scenario.payload is not None or scenario.realism.active or scenario.robot.name != "two_link":
        print("peer_drake: the 2-link arm without payload or realism only", file=sys.stderr)
        return 2
    _clock[0] = CLOCKS[args.clock]
    design = prepare(scenario)[0]
    duration = scenario.timing.duration
    print(
        f"{args.scenario}: linear PID, {duration:g} s at {scenario.timing.control_rate:g} Hz, seeds 0..{args.seeds - 1}"
    )
    columns = ["seed", "peak error, suite (rad)", "peak error, Drake (rad)", "largest relative difference"]
    columns += [f"suite (sim s / {args.clock} s)", f"Drake (sim s / {args.clock} s)"]
    print("| " + " | ".join(columns) + " |")
    print("|---|---|---|---|---|---|")
    agreement = [_agreement(scenario, design, seed, args) for seed in range(args.seeds)]
    load = [round(x, 2) for x in os.getloadavg()]
    rows = throughput(scenario, design, args)
    chosen = choose(rows)
    load = [load, [round(x, 2) for x in os.getloadavg()]]
    _print_throughput(rows, chosen, args, load)
    if args.json:
        doc = dict(vars(args), versions=_versions(), load=load, agreement=agreement, equal_peaks=EQUAL_PEAKS)
        doc.update(chosen, throughput=rows)
        Path(args.json).write_text(json.dumps(doc, indent=1) + "\n")
    return 0


def _print_throughput(rows: list[dict], chosen: dict, args, load: list) -> None:
    """The throughput table, each row's role (:func:`choose`) beside it, and the load average around it."""
    rounds = f"best of {args.repeats} alternating rounds (load average {load[0][0]} -> {load[1][0]})"
    print(f"\nThroughput, seed 0, {rounds}:\n")
    print(f"| how | peak error, seed 0 (rad) | relative to the suite's | sim s / {args.clock} s | role |")
    print("|---|---|---|---|---|")
    roles = {}
    for key, text in (("fastest", "Drake's fastest"), ("equal_accuracy", f"Drake at equal accuracy ({EQUAL_PEAKS:g})")):
        if chosen[key] is not None:
            roles[chosen[key]] = f"{roles[chosen[key]]}; {text}" if chosen[key] in roles else text
    for r in rows:
        peak = "–" if r["peak"] is None else ", ".join(f"{v:.6g}" for v in r["peak"])
        rel = "–" if r["rel"] is None else f"{r['rel']:.2g}"
        role = roles.get(r["how"], "another law" if r["kind"] == "drake_other" else "")
        print(f"| {r['how']} | {peak} | {rel} | {r['speed']:.1f} | {role} |")


def _agreement(scenario, design, seed: int, args) -> dict:
    """Seed ``seed`` in both simulators (best of ``args.repeats``), printed as a row and returned as data."""
    duration = scenario.timing.duration
    plant = scenario.plant(seed)
    suite_wall, drake_wall = [], []
    for _ in range(args.repeats):
        t0 = clock()
        tape = simulate(scenario=scenario, controller="pid", seed=seed, design=design, plant=plant)
        suite_wall.append(clock() - t0)
        q, wall = drake_run(scenario, design, seed, args.accuracy)
        drake_wall.append(wall)
    suite_peak = np.abs(tape.e).max(axis=0)
    drake_peak = np.abs(q - tape.q_r).max(axis=0)
    rel = float(np.max(np.abs(drake_peak - suite_peak) / suite_peak))
    suite, drake = duration / min(suite_wall), duration / min(drake_wall)
    print(
        f"| {seed} | {', '.join(f'{v:.6g}' for v in suite_peak)} | {', '.join(f'{v:.6g}' for v in drake_peak)} "
        f"| {rel:.2g} | {suite:.1f} | {drake:.1f} |"
    )
    return dict(
        seed=seed, suite_peak=suite_peak.tolist(), drake_peak=drake_peak.tolist(), rel=rel, speeds=[suite, drake]
    )


def _versions() -> dict:
    from importlib.metadata import version

    import mujoco

    return dict(
        python=platform.python_version(), mujoco=mujoco.__version__, numpy=np.__version__, drake=version("drake")
    )


if __name__ == "__main__":
    sys.exit(main())
