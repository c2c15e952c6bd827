"""The lockstep loop, the package's only loop: the runs of one scenario advance together, one period at a time.

:func:`simulate_batch` runs ``(controller, seed)`` pairs of one scenario and
returns a :class:`~nlhinf.loop.parts.Tape` for each; :func:`~nlhinf.loop.sim.simulate`
is a batch of one. Per control period it reads every plant's state, checks
them all with one numpy operation, computes each controller's torques for all
its runs at once (:mod:`nlhinf.control.controllers`, row by row, so a run's numbers
do not depend on what shares its batch), clips and holds them, and steps every
plant; a run that ends (:mod:`nlhinf.loop.parts` says when and why) leaves the
batch. Plants without constraints (the 2-link) step in one ``mujoco.rollout``
call per period; those whose joint friction is a constraint (the RM-10) step
with ``mj_step`` each, since a rollout call drops the solver's warm start
(``docs/runner.md``). ``tests/loop/test_batch.py`` checks the loop against the
plain oracle of ``tests/reference``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import mujoco
import mujoco.rollout
import numpy as np

from ..control.design import Design
from ..control.stacked import stack
from ..errors import DesignError
from ..model.plant import Plant
from ..model.scenario import Scenario
from .parts import (
    BAD_WARNINGS,
    Actuation,
    Sensing,
    Tape,
    error_reason,
    scheduled_events,
    state_joint,
    torque_joint,
    torque_reason,
    warning_joint,
)

__all__ = ["simulate_batch"]

_FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS
_CONTROL = int(mujoco.mjtState.mjSTATE_CTRL) | int(mujoco.mjtState.mjSTATE_QFRC_APPLIED)
#: MuJoCo's mjMAXVAL: a control above it is bad (BADCTRL), and zeroed
_MAXVAL = 1e10
#: where MuJoCo counts the warnings of a bad state (acceleration, position, velocity) and of a bad control
_QACC, _QPOS, _QVEL, _CTRL = (int(w) for w in BAD_WARNINGS)
#: looked up once: ``mujoco.mj_step`` per period costs two attribute lookups
_mj_step = mujoco.mj_step
_max, _sum = np.maximum.reduce, np.add.reduce


def _rollout_exact(m: mujoco.MjModel, io: Actuation) -> bool:
    """Whether ``mujoco.rollout`` steps this plant exactly as ``mj_step`` on its own MjData does.

    It does when nothing can reach the constraint solver, whose warm start a
    rollout call does not carry over (no joint limits, friction loss,
    equality constraints or tendons, contacts disabled), and when the motors
    are the controls ``0..n-1`` in card order.
    """
    contact_off = bool(m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONTACT) or m.ngeom == 0
    constraint_off = bool(m.opt.disableflags & mujoco.mjtDisableBit.mjDSBL_CONSTRAINT)
    free = (
        m.neq == 0 and m.ntendon == 0 and not m.jnt_limited.any() and not (m.dof_frictionloss > 0).any() and contact_off
    )
    return (free or constraint_off) and m.nu == len(io.act) and io.act == list(range(m.nu)) and m.nv == m.nu


def simulate_batch(
    *,
    scenario: Scenario,
    runs: Sequence[tuple[str, int]],
    design: Design,
    size: int | None = None,
    threads: int = 0,
    plants: Sequence[Plant] | None = None,
) -> list[Tape]:
    """Run ``(controller, seed)`` pairs of ``scenario`` in lockstep.

    Parameters
    ----------
    scenario : Scenario
    runs : sequence of (str, int)
        Controller names (keys of :data:`nlhinf.control.registry.CONTROLLERS`) and plant seeds.
    design : Design
        The scenario's design (:func:`nlhinf.design.checked.make_design`).
    size : int, optional
        Advance at most this many runs together (default: all).
    threads : int
        Threads of ``mujoco.rollout`` for constraint-free plants (0: this
        thread; a sweep's worker processes already use the cores).
    plants : sequence of Plant, optional
        Plants already built for the runs' scenario and seeds, one per run
        (each is reset to home); by default each run's is built here.

    Returns
    -------
    list of Tape
        In the order of ``runs``.
    """
    runs = [(c, int(s)) for c, s in runs]
    mismatch = design.belongs_to(scenario)
    if mismatch is not None:
        raise DesignError(f"scenario {scenario.name}: {mismatch}")
    split = size is not None and 0 < size < len(runs)  # a size of 0 or of all the runs is one batch
    if plants is not None:
        if len(plants) != len(runs):
            raise ValueError(f"{len(plants)} plants for {len(runs)} runs")
        if split:
            raise ValueError("plants are given for one batch: leave size out")
    if split:
        return [
            tape
            for i in range(0, len(runs), size)
            for tape in simulate_batch(scenario=scenario, runs=runs[i : i + size], design=design, threads=threads)
        ]
    return _Batch(scenario, runs, design, threads, plants).run() if runs else []


def _schedule(scenario: Scenario, time0: float, h: float) -> tuple[dict, np.ndarray, list]:
    """When each event falls, ``{(period, substep): [events]}``; the plants' time at each period's end; the events.

    An event applies at the first physics step whose time (as in the reference loop, tests/reference)
    ``d.time >= t_event - h / 2``; MuJoCo advances ``d.time`` by ``h`` per step,
    so the same sum, run here once, gives the same step for every plant.
    """
    events = scheduled_events(scenario)
    at: dict[tuple[int, int], list] = {}
    ends = np.empty(scenario.timing.steps)
    t, i, sub = time0, 0, scenario.timing.physics_substeps
    for k in range(scenario.timing.steps):
        for s in range(sub):
            while i < len(events) and t >= events[i][0] - 0.5 * h:
                at.setdefault((k, s), []).append(events[i])
                i += 1
            t += h
        ends[k] = t
    return at, ends, events


def _at_home(scenario: Scenario, runs: list[tuple[str, int]], plants: Sequence[Plant] | None) -> list[Plant]:
    """The runs' plants at home without payload: built here, or those given, reset."""
    if plants is None:
        return [scenario.plant(seed) for _, seed in runs]  # built at home, no payload
    key = mujoco.mjtObj.mjOBJ_KEY
    for p in plants:
        p.detach_payload()
        mujoco.mj_resetDataKeyframe(p.model, p.data, mujoco.mj_name2id(p.model, key, scenario.robot.home))
    return list(plants)


class _Batch:
    """The state of one lockstep batch (built by :func:`simulate_batch`)."""

    def __init__(
        self, scenario: Scenario, runs: list[tuple[str, int]], design: Design, threads: int = 0, plants=None
    ) -> None:
        robot = scenario.robot
        self.sc, self.runs, B, n = scenario, runs, len(runs), robot.n
        self.plants = _at_home(scenario, runs, plants)
        self.io = [Actuation.of(scenario, p.model, p.data) for p in self.plants]
        self.lo = np.array([a.lo for a in self.io])
        self.hi = np.array([a.hi for a in self.io])
        self.gear = np.array([a.gear for a in self.io])
        # the joints' motors as a view of ctrl where they are ctrl's first n entries, in order (every shipped card)
        self.ctrl = [p.data.ctrl[:n] if a.act == list(range(n)) else None for p, a in zip(self.plants, self.io)]
        N = scenario.timing.steps
        t = np.arange(N) * scenario.timing.period
        self.t = t
        self.q_r, self.qd_r, self.qdd_r = scenario.reference.sample(t)
        # the records, period by period (N, B, n): a period's rows are one block, written without a strided view
        self.Q, self.QD = np.zeros((N, B, n)), np.zeros((N, B, n))
        self.TAU, self.TAU_APP = np.zeros((N, B, n)), np.zeros((N, B, n))
        self.ROBUST = np.zeros((N, B))
        self.real = None
        self.TAU_MOTOR = self.TAU  # without realism the motors produce the command
        if scenario.realism.active:
            seeds = [s for _, s in runs]
            self.real = Sensing(scenario.realism, seeds, N, n, scenario.timing.period, robot.gear_ratios)
            self.TAU_MOTOR = np.zeros((N, B, n))
            self.Q_MEAS, self.QD_MEAS = np.zeros((N, B, n)), np.zeros((N, B, n))
        self.TAU_DIST = np.zeros((N, n))
        self.length = np.full(B, N)
        self.reason = [""] * B
        self.joint: list[int | None] = [None] * B  # the joint that ended each run (Tape.diverged_joint)
        self.groups = self._stack(design)
        h = self.plants[0].model.opt.timestep
        self.at, self.ends, events = _schedule(scenario, float(self.plants[0].data.time), h)
        # The latest a plant that MuJoCo reset in a period can end it: a reset sets the time to 0 and the
        # rollout stops that plant after the step. A period that ends no later (period 0 from time 0 with one
        # substep) would hide a reset from the rollout's time check, so it steps plant by plant.
        self._reset_end = 0.0
        for _ in range(scenario.timing.physics_substeps):
            self._reset_end += h
        self.event_periods = {k for k, _ in self.at}
        self.disturbance_start = events[0][0] if events else None
        self.due = self._disturbances()  # and TAU_DIST: the same for every run, so written here once
        self.sub = scenario.timing.physics_substeps
        self.models = [p.model for p in self.plants]
        self.datas = [p.data for p in self.plants]
        # the warning counters, live views (MjData.warning.number), read as one list per period
        self.warns = [p.data.warning.number for p in self.plants]
        self._rollout_setup(threads)
        # A batch of one that steps its own MjData reads its state from the plant and writes its motors'
        # controls there (views of qpos, qvel and ctrl): no copies per period.
        self.direct = B == 1 and self.states is None and self.ctrl[0] is not None
        self._abs = np.zeros((B, n))  # scratch of the torque check
        self._small = B * n <= 16  # the checks' fast path (see _states_fine)
        # the applied torque's identities: no finite limit (the clip passes every number through) and unit gears
        self._clip = bool(np.isfinite(self.lo).any() or np.isfinite(self.hi).any())
        self._unit_gear = bool((self.gear == 1.0).all())
        self._u_bounded = self._controls_bounded()

    def _controls_bounded(self) -> bool:
        """Whether every live run's control is below MuJoCo's mjMAXVAL by construction: without realism a live
        run's command is within limits.max_torque (the torque check), the clip keeps it within its finite
        limits, and the gears divide it; then the rollout's check of the controls is not needed."""
        if self.real is not None:
            return False
        finite = [abs(x) for x in (*self.lo.ravel(), *self.hi.ravel()) if math.isfinite(x)]
        peak = max([self.sc.limits.max_torque, *finite])
        with np.errstate(divide="ignore"):  # a zero gear: an infinite bound, so the check stays
            return math.isfinite(peak) and bool(np.all(peak / np.abs(self.gear) < 0.5 * _MAXVAL))

    def _stack(self, design: Design) -> list[list]:
        """(stacked controller, global run indices, its reference) of each controller, in first-appearance order."""
        groups, runs, B = [], self.runs, len(self.runs)
        for name in dict.fromkeys(c for c, _ in runs):
            idx = np.array([i for i, (c, _) in enumerate(runs) if c == name])
            # every run in order (a batch of one, or of one controller): None, the whole arrays, no copy per period
            sel = None if np.array_equal(idx, np.arange(B)) else idx
            ctrl = stack(name, self.sc.nominal_model, design, len(idx))
            # the reference as the controller takes it: rows (1, n) where it may (StackedController.reference_rows)
            refs = tuple(r[:, None, :] if ctrl.reference_rows else r for r in (self.q_r, self.qd_r, self.qdd_r))
            groups.append([ctrl, sel, refs])
        return groups

    def _rollout_setup(self, threads: int) -> None:
        """The rollout's state array, pool and buffers where every plant may step in it; else states is None."""
        # constraint-free plants step in one mujoco.rollout call per period (module docstring); a batch of one
        # steps its plant's own MjData, the same steps without the call's fixed cost
        self.states = None
        if len(self.runs) > 1 and all(_rollout_exact(p.model, a) for p, a in zip(self.plants, self.io)):
            m0, B, sub = self.models[0], len(self.runs), self.sc.timing.physics_substeps
            nstate = mujoco.mj_stateSize(m0, _FULL)
            self.states = np.zeros((len(self.runs), nstate))
            for p, row in zip(self.plants, self.states):
                mujoco.mj_getState(p.model, p.data, row, _FULL)
            self._pool = mujoco.rollout.Rollout(nthread=threads)
            self._scratch = [mujoco.MjData(m0) for _ in range(max(1, threads))]
            self._control = np.zeros((B, sub, mujoco.mj_stateSize(m0, _CONTROL)))
            self._out = np.zeros((B, sub, nstate))

    # ------------------------------------------------------------------ the loop
    def close(self) -> None:
        if self.states is not None:
            self._pool.close()

    def run(self) -> list[Tape]:
        messages: list[str] = []
        previous = mujoco.get_mju_user_warning()
        mujoco.set_mju_user_warning(messages.append)
        try:
            self._loop(messages)
        finally:
            mujoco.set_mju_user_warning(previous)
            self.close()
            for p in self.plants:
                p.detach_payload()
        return [self._tape(i) for i in range(len(self.runs))]

    def _end(self, i: int, k: int, why: str, joint: int | None) -> None:
        self.length[i], self.reason[i], self.joint[i] = k, why, joint

    def _drop(self, ended: np.ndarray) -> None:
        """Take the runs ``ended`` (global indices) out of their controllers' batches."""
        for g in self.groups:
            if g[1] is None:
                g[1] = np.arange(len(self.runs))
            mask = ~np.isin(g[1], ended)
            if not mask.all():
                g[0].keep(mask)
                g[1] = g[1][mask]

    def _buffers(self) -> tuple:
        """The loop's state, command and error buffers (b, n), with flat views of the first three made once
        for the checks' lists (a view made per period costs about a small ufunc call)."""
        B, n, io = len(self.runs), self.sc.robot.n, self.io
        if self.direct:  # views of the plant's state and controls (see __init__)
            q, qd, u = io[0].q[None], io[0].qd[None], self.ctrl[0][None]
        else:
            q, qd, u = np.zeros((B, n)), np.zeros((B, n)), np.zeros((B, n))
            for i in range(B):
                q[i], qd[i] = io[i].q, io[i].qd
        err = np.zeros((B, n))
        return q, qd, u, err, (q.reshape(-1), qd.reshape(-1), err.reshape(-1))

    def _loop(self, messages: list[str]) -> None:
        """The periods: a run's per-period path (the reference loop's, tests/reference), each step for every
        live run at once."""
        B, N, sub = len(self.runs), self.sc.timing.steps, self.sub
        q_rows, TAU, real = self.q_r[:, None, :], self.TAU, self.real  # q_r as rows (1, n): see _Batch.groups
        live, alive = np.ones(B, dtype=bool), list(range(B))
        q, qd, u, err, flat = self._buffers()
        TAUF, Q, QD, TAU_APP, TAU_MOTOR = TAU.reshape(N, -1), self.Q, self.QD, self.TAU_APP, self.TAU_MOTOR
        by_run = TAU.transpose(1, 0, 2)  # the commands as the sensing reads them, (B, N, n)
        lo, hi, gear, maximum, minimum = self.lo, self.hi, self.gear, np.maximum, np.minimum
        m0, d0 = self.models[0], self.datas[0]
        for k in range(N):
            Q[k], QD[k] = q, qd
            np.subtract(q, q_rows[k], out=err)
            if not self._states_fine(err, qd, flat):
                alive = self._check_states(k, q, qd, live, alive)
            q_m, qd_m = (q, qd) if real is None else real.measure(k, q, qd)
            if real is not None:
                self.Q_MEAS[k], self.QD_MEAS[k] = q_m, qd_m
            tau = TAU[k]
            for ctrl, idx, (r, rd, rdd) in self.groups:
                if idx is None:  # the whole batch
                    tau[...] = ctrl.compute(q_m, qd_m, r[k], rd[k], rdd[k])
                elif ctrl.size:
                    tau[idx] = ctrl.compute(q_m[idx], qd_m[idx], r[k], rd[k], rdd[k])
                if ctrl.robust:
                    self.ROBUST[k, idx if idx is not None else slice(None)] = ctrl.robust_norm
            if not self._torques_fine(tau, TAUF[k]):
                alive = self._check_torques(k, tau, live, alive)
            if not alive:
                return
            if real is not None:
                TAU_MOTOR[k] = real.actuate(k, by_run)
            applied = TAU_APP[k]
            if self._clip:  # np.clip's bits (NaN passes through both) without its Python wrapper
                minimum(maximum(TAU_MOTOR[k], lo, out=applied), hi, out=applied)
            else:  # no finite limit: the clip is the identity, to the bit
                applied[...] = TAU_MOTOR[k]
            if self._unit_gear:  # x / 1 is x
                u[...] = applied
            else:
                np.divide(applied, gear, out=u)
            due = self.due.get(k)  # (events by substep, the torque after each), or None in most periods
            if self.direct and due is None:  # _advance's common case, without its call
                _mj_step(m0, d0, sub)
                ended = [0] if self._warned(0, k, messages) else []
            elif self.direct:
                ended = [0] if self._advance(0, k, due, messages) else []
            else:
                ended = self._step_all(k, u, due, alive, q, qd, messages)
            if ended:
                mask = np.zeros(B, dtype=bool)
                mask[ended] = True
                alive = self._finish(mask, live)

    def _step_all(self, k: int, u: np.ndarray, due, alive: list[int], q, qd, messages: list[str]) -> list[int]:
        """Step every live plant over period k (:meth:`_rollout` where it may, else plant by plant) and copy
        their states into ``q, qd``; the runs that ended."""
        n, hold = self.sc.robot.n, self.TAU_DIST[k]
        if (
            self.states is not None
            and self.ends[k] > self._reset_end
            and not (due is not None and any(due[0][1:]))
            and (self._u_bounded or not (np.abs(u[alive]) > _MAXVAL).any())
        ):
            return self._rollout(k, u, due, hold, alive, q, qd, messages)
        if self.states is None and due is None:
            return self._step_each(k, u, alive, q, qd, messages)
        ended = []
        for i in alive:
            if self._step_plant(i, k, u[i], due, hold, messages):
                ended.append(i)
            elif self.states is None:
                q[i], qd[i] = self.io[i].q, self.io[i].qd
            else:
                q[i], qd[i] = self.states[i, 1 : 1 + n], self.states[i, 1 + n : 1 + 2 * n]
        return ended

    def _step_each(self, k: int, u: np.ndarray, alive: list[int], q, qd, messages: list[str]) -> list[int]:
        """:meth:`_step_plant` of every live plant on its own MjData in a period without events, without its
        calls (a plant's step is some tens of microseconds; the calls were a tenth of it); the runs that ended."""
        ended = []
        sub, models, datas, ctrl, io, warns = self.sub, self.models, self.datas, self.ctrl, self.io, self.warns
        for i in alive:
            view = ctrl[i]
            if view is None:  # motors elsewhere in ctrl: the general way
                if self._step_plant(i, k, u[i], None, self.TAU_DIST[k], messages):
                    ended.append(i)
                else:
                    q[i], qd[i] = io[i].q, io[i].qd
                continue
            view[:] = u[i]
            _mj_step(models[i], datas[i], sub)
            w = warns[i].tolist()
            if (w[_QACC] or w[_QPOS] or w[_QVEL] or w[_CTRL]) and self._warned(i, k, messages):
                ended.append(i)
            else:
                q[i], qd[i] = io[i].q, io[i].qd
        return ended

    def _states_fine(self, d: np.ndarray, qd: np.ndarray, flat: tuple) -> bool:
        """Whether every state passes the check at a glance: ``d = q - q_r`` (b, n) within the error limit and
        every number finite (False sends the period to :meth:`_check_states`, which decides run by run)."""
        max_error = self.sc.limits.max_error
        if self._small:  # a few numbers: Python's max, min and sum on a list cost less than numpy's reductions
            e = flat[2].tolist()
            # |d| <= E is d <= E and -d <= E; the sum catches a NaN, which max and min may pass over
            return max(e) <= max_error and -min(e) <= max_error and math.isfinite(sum(e) + sum(flat[1].tolist()))
        # a non-finite q makes the largest |error| NaN or inf, which fails the limit
        # (the ufuncs' reductions: the methods' Python wrappers cost as much as the work at these sizes)
        return _max(np.abs(d, out=d), axis=None) <= max_error and math.isfinite(_sum(qd, axis=None))

    def _check_states(self, k: int, q, qd, live: np.ndarray, alive: list[int]) -> list[int]:
        """End the live runs whose state at sample k is non-finite or too far off; the runs still live."""
        max_error = self.sc.limits.max_error
        finite = np.isfinite(q.sum(axis=1) + qd.sum(axis=1))
        over = np.abs(q - self.q_r[k]).max(axis=1) > max_error
        bad = live & (~finite | over)
        if not bad.any():
            return alive
        for i in np.flatnonzero(bad):
            why = error_reason(max_error) if finite[i] else "non-finite state"
            self._end(i, k, why, state_joint(q[i], qd[i], self.q_r[k]))
        return self._finish(bad, live)

    def _torques_fine(self, tau: np.ndarray, flat: np.ndarray) -> bool:
        """Whether every command ``tau`` (b, n; ``flat`` its flat view) is finite and within the limit."""
        max_torque = self.sc.limits.max_torque
        if self._small:  # as in _states_fine: the sum catches a NaN
            t = flat.tolist()
            return max(t) <= max_torque and -min(t) <= max_torque and math.isfinite(sum(t))
        return _max(np.abs(tau, out=self._abs), axis=None) <= max_torque  # NaN fails

    def _check_torques(self, k: int, tau: np.ndarray, live: np.ndarray, alive: list[int]) -> list[int]:
        """End the live runs whose command ``tau`` (b, n) at sample k is non-finite or above the limit; the runs
        still live."""
        max_torque = self.sc.limits.max_torque
        peak = np.abs(tau).max(axis=1)
        bad = live & ~(peak <= max_torque)  # also true for NaN
        if not bad.any():
            return alive
        for i in np.flatnonzero(bad):
            self._end(i, k, torque_reason(peak[i], max_torque), torque_joint(tau[i]))
        return self._finish(bad, live)

    def _disturbances(self) -> dict[int, tuple[list, list]]:
        """The periods with events: ``{k: (events by substep, the disturbance torque after each)}``; writes
        ``TAU_DIST``, the torque held at each period's start (after its first substep's events)."""
        n, sub = self.sc.robot.n, self.sc.timing.physics_substeps
        dist, last, due = np.zeros(n), 0, {}
        for k in sorted(self.event_periods):
            self.TAU_DIST[last:k] = dist
            events = [self.at.get((k, s)) for s in range(sub)]
            after = []
            for e in events:
                dist = self._sum(e, dist)
                after.append(dist)
            due[k] = (events, after)
            self.TAU_DIST[k] = after[0]
            last = k + 1
        self.TAU_DIST[last:] = dist
        return due

    def _step_plant(self, i: int, k: int, u: np.ndarray, due, hold: np.ndarray, messages: list[str]) -> str:
        """Hold ``u`` on plant i over period k with MuJoCo's ``mj_step``, one physics step at a time.

        ``due`` is period k's entry of :meth:`_disturbances` (None without events); ``hold`` the disturbance
        torque from the period's start.

        Returns why the run ended (its reason is filed), or "" if it goes on.
        """
        m, d = self.models[i], self.datas[i]
        if self.states is not None:  # this plant's state lives in the rollout's array: load it, and back after
            mujoco.mj_setState(m, d, self.states[i], _FULL)
            d.qfrc_applied[:] = hold
        view = self.ctrl[i]
        if view is not None:
            view[:] = u
        else:
            d.ctrl[self.io[i].act] = u
        if self.states is None:
            return self._advance(i, k, due, messages)
        self._advance(i, k, due, None)
        mujoco.mj_getState(m, d, self.states[i], _FULL)
        return self._warned(i, k, messages)

    def _advance(self, i: int, k: int, due, messages: list[str] | None) -> str:
        """Step plant i over period k, its controls set, with period k's events (``due``, as
        :meth:`_step_plant`); then, unless ``messages`` is None, :meth:`_warned`."""
        m, d = self.models[i], self.datas[i]
        if due is None:
            _mj_step(m, d, self.sub)  # the substeps in one call: MuJoCo loops mj_step itself
        else:
            for events, dist in zip(*due):
                if events:
                    self._apply(i, events, dist)
                mujoco.mj_step(m, d)
        return "" if messages is None else self._warned(i, k, messages)

    def _warned(self, i: int, k: int, messages: list[str]) -> str:
        """Why run i ended if its plant warned over period k (its reason is filed), or ""."""
        w = self.warns[i].tolist()
        if w[_QACC] or w[_QPOS] or w[_QVEL] or w[_CTRL]:
            # a bad control is this sample's command; a bad state is the end of its period
            why = "MuJoCo: " + (messages[-1] if messages else "unstable simulation")
            self._end(i, k + (0 if w[_CTRL] else 1), why, warning_joint(why, self.io[i].act))
            messages.clear()
            return why
        return ""

    def _rollout(self, k: int, u: np.ndarray, due, hold: np.ndarray, alive: list[int], q, qd, messages) -> list[int]:
        """Step every live plant over period k in one ``mujoco.rollout`` call; the runs that ended.

        MuJoCo resets a plant whose state goes bad, and its time with it: a
        plant whose time is not the period's end warned, and its period is
        replayed with ``mj_step`` step by step, so that it ends where MuJoCo warned, with its message, as a
        plant stepped on its own does.
        """
        n, S = self.sc.robot.n, self.states
        if due is not None and due[0][0]:
            for i in alive:  # a payload picked up at the period's start changes that plant's model
                self._apply(i, due[0][0], hold)
        b = len(alive)
        if b == len(self.runs):  # every run live: the arrays themselves, no gather (S keeps the start)
            sel, start, models, control, out = slice(None), S, self.models, self._control, self._out
            control[:, :, :n] = u[:, None, :]
        else:
            sel = np.asarray(alive)
            start, models, control, out = S[sel], [self.models[i] for i in alive], self._control[:b], self._out[:b]
            control[:, :, :n] = u[sel, None, :]
        control[:, :, n:] = hold
        self._pool.rollout(
            models,
            self._scratch,
            start,
            control,
            control_spec=_CONTROL,
            skip_checks=True,
            nstep=self.sc.timing.physics_substeps,
            state=out,
        )
        end = out[:, -1]
        time_k = float(self.ends[k])
        if end[:, 0].tolist().count(time_k) == b:  # every plant at the period's end: none was reset
            S[sel] = end
            q[sel] = end[:, 1 : 1 + n]
            qd[sel] = end[:, 1 + n : 1 + 2 * n]
            return []
        return self._after_reset(k, u, hold, alive, end, time_k, q, qd, messages)

    def _after_reset(self, k: int, u, hold, alive: list[int], end: np.ndarray, time_k: float, q, qd, messages):
        """Take the rollout's end states ``end`` of the plants that ran through period k, and replay with
        ``mj_step`` those that MuJoCo reset (their time is not ``time_k``); the runs that ended."""
        n, S = self.sc.robot.n, self.states
        ended = []
        for row, i in enumerate(alive):
            if end[row, 0] == time_k:
                S[i] = end[row]
            elif self._step_plant(i, k, u[i], None, hold, messages):  # S[i] still holds the period's start
                ended.append(i)
                continue
            # a replay that goes on cannot happen for a deterministic step; kept consistent if it does
            q[i], qd[i] = S[i, 1 : 1 + n], S[i, 1 + n : 1 + 2 * n]
        return ended

    def _finish(self, ended: np.ndarray, live: np.ndarray) -> list[int]:
        """End the runs of the mask ``ended``; the runs still live."""
        live[ended] = False
        self._drop(np.flatnonzero(ended))
        return np.flatnonzero(live).tolist()

    @staticmethod
    def _sum(events: list | None, dist_now: np.ndarray) -> np.ndarray:
        """The disturbance torque after ``events`` (a new array if they change it)."""
        if not events:
            return dist_now
        dist_now = dist_now.copy()
        for _, j, torque in events:
            if j >= 0:
                dist_now[j] += torque
        return dist_now

    def _apply(self, i: int, events: list, dist: np.ndarray) -> None:
        """Apply one physics step's events to plant i: the payload, or the joints' torques ``dist``."""
        for _, j, _ in events:
            if j < 0:
                self.plants[i].attach_payload(self.sc.payload)
            else:
                self.plants[i].data.qfrc_applied[j] = dist[j]

    def _tape(self, i: int) -> Tape:
        c, seed = self.runs[i]
        sc, p, L = self.sc, self.plants[i], int(self.length[i])
        tau = self.TAU[:L, i].copy()
        reason = self.reason[i]
        return Tape(
            scenario=sc.name,
            controller=c,
            seed=seed,
            control_rate=sc.timing.control_rate,
            joint_names=sc.robot.joints,
            t=self.t[:L].copy(),
            q=self.Q[:L, i].copy(),
            qd=self.QD[:L, i].copy(),
            q_r=self.q_r[:L].copy(),
            qd_r=self.qd_r[:L].copy(),
            qdd_r=self.qdd_r[:L].copy(),
            tau=tau,
            tau_applied=self.TAU_APP[:L, i].copy(),
            tau_motor=tau if self.real is None else self.TAU_MOTOR[:L, i].copy(),
            tau_dist=self.TAU_DIST[:L].copy(),
            robust=self.ROBUST[:L, i].copy(),
            diverged=bool(reason),
            diverged_time=float(L * sc.timing.period) if reason else None,
            reason=reason,
            plant_parameters=dict(p.parameters),
            plant_factors=dict(p.factors),
            disturbance_start=self.disturbance_start,
            q_meas=None if self.real is None else self.Q_MEAS[:L, i].copy(),
            qd_meas=None if self.real is None else self.QD_MEAS[:L, i].copy(),
            diverged_joint=self.joint[i],
        )
