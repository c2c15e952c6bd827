"""Mutation check of the test suite: plausible one-line bugs that `make test` must catch (`make mutation`).

Each mutation is applied to a fresh copy of the repository (the working tree
is never touched), the tests that should catch it run there (fast subset,
stopping at the first failure), and the mutation is *caught* when they fail.
The first eight are the bugs a probe of the first wave's suite found
surviving; the rest guard the numerical core. Every mutation of the loop or a
control law is to the core (the lockstep loop and the stacked laws, which
produce the README's numbers), never to the oracle in ``tests/reference``.
The last block (issue 31) flips rules at their edges; an entry is kept only if
it changes an output a user reads, which its comment names. Exit status 1 if
any survives.

    python benchmarks/tools/mutation.py            # all of them
    python benchmarks/tools/mutation.py 3 7        # by number
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]  # benchmarks/tools/ -> the checkout

#: (what the bug is, file, text, replacement, tests that must catch it: pytest arguments, files or node ids)
MUTATIONS = [
    (
        "saturation from the peak |tau| instead of tau vs the applied torque",
        "nlhinf/loop/metrics.py",
        "np.mean(tape.tau_motor != tape.tau_applied, axis=0)",
        "np.mean(np.abs(tape.tau) >= np.abs(tape.tau).max(axis=0), axis=0)",
        ["tests/loop/test_metrics.py"],
    ),
    (
        "after-disturbance peak over the whole run",
        "nlhinf/loop/metrics.py",
        "mask = tape.t >= tape.disturbance_start",
        "mask = tape.t >= 0.0",
        ["tests/loop/test_metrics.py"],
    ),
    (
        "median interval at level 0.90 instead of 0.95",
        "nlhinf/analysis/statistics.py",
        "def median_interval(values: np.ndarray, level: float = 0.95)",
        "def median_interval(values: np.ndarray, level: float = 0.90)",
        ["tests/analysis/test_statistics.py"],
    ),
    (
        "diverged runs kept in the comparison's metrics",
        "nlhinf/analysis/compare.py",
        "np.full(len(joints), np.nan) if run is None or run.diverged else",
        "np.full(len(joints), np.nan) if run is None else",
        ["tests/analysis/test_compare.py"],
    ),
    (
        "MCAP header stamps off by a factor 1000",
        "nlhinf/sweep/recording.py",
        'values["nsec"] = stamps % 1_000_000_000',
        'values["nsec"] = (stamps // 1000) % 1_000_000_000',
        ["tests/sweep/test_recording.py"],
    ),
    (
        "/disturbance carries the command instead of the disturbance",
        "nlhinf/sweep/recording.py",
        '("/disturbance", None, None, tape.tau_dist)',
        '("/disturbance", None, None, tape.tau)',
        ["tests/sweep/test_recording.py"],
    ),
    (
        "integral updated before the torque instead of after",
        "nlhinf/control/controllers.py",
        "        tau = self._torque(q, qd, qdd_r)\n"
        "        np.add(self._xint, np.multiply(self._Ts, self._xe, out=self._step), out=self._xint)",
        "        np.add(self._xint, np.multiply(self._Ts, self._xe, out=self._step), out=self._xint)\n"
        "        tau = self._torque(q, qd, qdd_r)",
        ["tests/control/test_controllers.py"],
    ),
    (
        "NaN written into JSON",
        "nlhinf/codec.py",
        "return value if math.isfinite(value) else None",
        "return value",
        ["tests/test_codec.py", "tests/app/test_cli.py"],
    ),
    (
        "sign of Delta v flipped",
        "nlhinf/control/controllers.py",
        "scale = -xi /",
        "scale = xi /",
        ["tests/loop/test_sim.py", "tests/control/test_controllers.py"],
    ),
    (
        "K_P built from T2 twice (T3 dropped)",
        "nlhinf/control/synthesis.py",
        "np.hstack([self.T2, self.T3, np.zeros((n, n))])",
        "np.hstack([self.T2, self.T2, np.zeros((n, n))])",
        ["tests/control/test_synthesis.py"],
    ),
    (
        "Coriolis product by polarisation with 1/2 instead of 1/4",
        "nlhinf/model/dynamics.py",
        "        out *= 0.25",
        "        out *= 0.5",
        ["tests/model/test_dynamics.py"],
    ),
    (
        "quintic acceleration halved",
        "nlhinf/model/trajectories.py",
        "ddp = (60 * s - 180 * s**2 + 120 * s**3) / T**2",
        "ddp = (30 * s - 90 * s**2 + 60 * s**3) / T**2",
        ["tests/model/test_trajectories.py"],
    ),
    (
        "plant factors drawn only above nominal",
        "nlhinf/model/plant.py",
        "rng.uniform(-fraction, fraction, size=len(names))",
        "rng.uniform(0.0, fraction, size=len(names))",
        ["tests/model/test_plant.py"],
    ),
    (
        "disturbance applied one physics step late",
        "nlhinf/loop/batch.py",
        "t >= events[i][0] - 0.5 * h",
        "t >= events[i][0] + 0.5 * h",
        ["tests/loop/test_sim.py"],
    ),
    (
        "zero-order-hold map with Ts^2 instead of Ts^2 / 2",
        "nlhinf/design/stability.py",
        "G = np.vstack([Ts * eye, 0.5 * Ts**2 * eye, np.zeros((n, n))])",
        "G = np.vstack([Ts * eye, Ts**2 * eye, np.zeros((n, n))])",
        ["tests/design/test_stability.py"],
    ),
    (
        "boundary-layer check ignores the layer's normalisation",
        "nlhinf/design/boundary_layer.py",
        "cs = [design.layer_scale * g / design.epsilon for g in gain_scales]",
        "cs = [g / design.epsilon for g in gain_scales]",
        ["tests/design/test_boundary_layer.py"],
    ),
    # The bugs a second probe (issue 18, item 8) found surviving the fast suite; each is caught by a test that
    # asserts values from first principles (a node id: the one test that must catch it, fast).
    (
        "/tf rotations written as MuJoCo's (w, x, y, z) instead of ROS's (x, y, z, w)",
        "nlhinf/sweep/recording.py",
        "pose = np.concatenate([pos, quat[..., [1, 2, 3, 0]]], axis=2)",
        "pose = np.concatenate([pos, quat], axis=2)",
        ["tests/sweep/test_recording.py::test_each_tf_rotation_is_mujocos_body_quaternion_in_ros_order"],
    ),
    (
        "batched RNL PID with phi = 'ed' reading e instead of ed",
        "nlhinf/control/controllers.py",
        'qd if design.phi == "qd" else x[:, : self.n]',
        'qd if design.phi == "qd" else x[:, self.n : 2 * self.n]',
        [
            "tests/loop/test_batch.py::test_the_batched_rnl_pid_with_phi_ed_gives_the_reference_numbers",
            "tests/control/test_controllers.py",
        ],
    ),
    (
        "batched computed torque multiplying T1^-1 and M in the wrong order (non-scalar T1)",
        "nlhinf/control/controllers.py",
        "self._y = _rows(M, _rows(self.T1_inv, np.linalg.solve(",
        "self._y = _rows(self.T1_inv, _rows(M, np.linalg.solve(",
        [
            "tests/loop/test_batch.py::test_the_batched_computed_torque_with_a_non_scalar_t1_gives_the_reference_numbers",
            "tests/control/test_controllers.py",
        ],
    ),
    (
        "every batched tape carrying the first run's plant",
        "nlhinf/loop/batch.py",
        "sc, p, L = self.sc, self.plants[i], int(self.length[i])",
        "sc, p, L = self.sc, self.plants[0], int(self.length[i])",
        ["tests/loop/test_batch.py::test_each_batched_tape_carries_its_own_plants_parameters_and_factors"],
    ),
    (
        "recording stride max_rate / control_rate (a 50 kHz run recorded at 50 kHz)",
        "nlhinf/sweep/recording.py",
        "stride = max(1, int(np.ceil(tape.control_rate / max_rate)))",
        "stride = max(1, int(np.ceil(max_rate / tape.control_rate)))",
        ["tests/sweep/test_recording.py::test_a_50_khz_recording_holds_one_joint_state_message_per_millisecond"],
    ),
    (
        "velocity filter's cut-off in Hz taken as rad/s",
        "nlhinf/loop/parts.py",
        "1.0 - math.exp(-2 * math.pi * r.velocity_cutoff * Ts)",
        "1.0 - math.exp(-r.velocity_cutoff * Ts)",
        ["tests/loop/test_sim.py::test_a_ramp_through_the_velocity_filter_reads_v_one_minus_exp_2pi_fc_k_T"],
    ),
    (
        "journal rows matched by scenario name instead of content hash on --resume",
        "nlhinf/sweep/bench.py",
        "result.scenario_hash != scenario.content_hash",
        "result.scenario != scenario.name",
        ["tests/sweep/test_resume.py::test_resuming_a_same_named_scenario_of_other_content_reuses_nothing"],
    ),
    # The realism fixes of the same issue (item 9): each undone is caught.
    (
        "position and torque noise drawn from one stream",
        "nlhinf/loop/parts.py",
        "tau = [_stream(seed, _TORQUE_STREAM) for seed in seeds]",
        "tau = pos",
        ["tests/loop/test_sim.py::test_turning_torque_noise_on_leaves_the_position_noise_unchanged_bit_for_bit"],
    ),
    (
        "actuator lag holding the end-of-period value over the period",
        "nlhinf/loop/parts.py",
        "out = u + self.c_lag * gap",
        "out = u + self.e_lag * gap",
        ["tests/loop/test_sim.py::test_an_actuator_lag_gives_the_plant_the_exact_period_average_of_a_first_order_lag"],
    ),
    (
        "/joint_states_measured carrying the true state",
        "nlhinf/sweep/recording.py",
        '("/joint_states_measured", tape.q_meas, tape.qd_meas, None)',
        '("/joint_states_measured", tape.q, tape.qd, None)',
        [
            "tests/sweep/test_recording.py::"
            "test_the_measured_joint_states_are_what_the_controller_read_and_differ_from_the_true_state"
        ],
    ),
    (
        "encoder_rounding = 'floor' truncating toward zero",
        "nlhinf/loop/parts.py",
        'self._count = np.floor if r.encoder_rounding == "floor" else np.round',
        'self._count = np.trunc if r.encoder_rounding == "floor" else np.round',
        ["tests/loop/test_sim.py::test_the_encoder_rounds_to_the_nearest_count_or_floors_to_the_count_below"],
    ),
]


#: The statistics a user reads (the verdicts issue): each pinned by value in tests/analysis/test_pinned_statistics.py.
PINNED = ["tests/analysis/test_pinned_statistics.py"]
MUTATIONS += [
    (
        "peak |int e dt| computed from |e|",
        "nlhinf/loop/metrics.py",
        "np.abs(np.cumsum(tape.e, axis=0)).max(axis=0)",
        "np.cumsum(np.abs(tape.e), axis=0).max(axis=0)",
        PINNED,
    ),
    (
        "the 'all joints' ratio reduced over seeds instead of joints",
        "nlhinf/analysis/claims.py",
        "return pa.max(axis=1) / pb.max(axis=1)",
        "return pa.max(axis=0) / pb.max(axis=0)",
        PINNED,
    ),
    (
        "the CVaR tail of floor(level n) seeds instead of ceil",
        "nlhinf/analysis/statistics.py",
        "k = max(1, int(np.ceil(level * len(v))))",
        "k = max(1, int(np.floor(level * len(v))))",
        PINNED,
    ),
    (
        "the sensitivity ranking by signed instead of absolute rho",
        "nlhinf/analysis/tables.py",
        "key=lambda r: -abs(r[1]) if np.isfinite(r[1]) else 0.0",
        "key=lambda r: -r[1] if np.isfinite(r[1]) else 0.0",
        PINNED,
    ),
    (
        "the win-rate table with the pair swapped",
        "nlhinf/analysis/tables.py",
        "k, n = win_rates(comp, a, b)",
        "k, n = win_rates(comp, b, a)",
        PINNED,
    ),
    (
        "the 'every joint < 1' claim counting medians instead of intervals",
        "nlhinf/analysis/claims.py",
        "better = sum(mi.high < 1.0 for mi in meds if mi.n >= 2)",
        "better = sum(mi.median < 1.0 for mi in meds if mi.n >= 2)",
        PINNED,
    ),
    (
        "the regression tolerance as an absolute 0.03 instead of 3 %",
        "nlhinf/app/regression.py",
        "abs(c - b) > tol * abs(b)",
        "abs(c - b) > tol",
        PINNED,
    ),
    (
        "the robustness walk of velocity_cutoff starting at the largest departure",
        "nlhinf/model/scenario.py",
        'axis="velocity_cutoff", title="velocity filter (Hz)", descending=True)',
        'axis="velocity_cutoff", title="velocity filter (Hz)")',
        PINNED,
    ),
    (
        "the verdict's interval from the bootstrap's range instead of the order statistics",
        "nlhinf/analysis/statistics.py",
        "return MedianInterval(float(np.median(v)), float(v[k - 1]), float(v[n - k]), coverage, n, k)",
        "return MedianInterval(float(np.median(v)), float(v[0]), float(v[n - 1]), coverage, n, k)",
        ["tests/analysis/test_statistics.py"],
    ),
    (
        "the equivalence rule as an overlap test",
        "nlhinf/analysis/statistics.py",
        "if a <= low and _within_upper(high, b):",
        "if low <= b and high >= a:",
        ["tests/analysis/test_statistics.py"],
    ),
]


#: The verdict table's power, band, seeds and distance and the claims file's checks (issue 30).
MUTATIONS += [
    (
        "the bootstrap power drawn from the observed ratios, not moved to the paper's figure",
        "nlhinf/analysis/statistics.py",
        "return x - np.median(x, axis=-1, keepdims=True) + math.log(paper)",
        "return x",
        ["tests/analysis/test_statistics.py"],
    ),
    (
        "the power interval's inner samples drawn from the outer samples' stream",
        "nlhinf/analysis/statistics.py",
        "idx = _draws(seed + 2, inner, m, m)",
        "idx = _draws(seed + 1, inner, m, m)",
        ["tests/analysis/test_statistics.py"],
    ),
    (
        "an improvement claim's band not stopped at one",
        "nlhinf/analysis/statistics.py",
        "        f = min(f, 1.0 / paper)\n",
        "        f = f\n",
        ["tests/analysis/test_statistics.py"],
    ),
    (
        "the seeds for the power target read at the end of the rank's run, not its start",
        "nlhinf/analysis/statistics.py",
        "return ends[hi - 1] + 1 if hi > 0 else max(min_seeds, 2)",
        "return ends[hi]",
        ["tests/analysis/test_statistics.py"],
    ),
    (
        "a power printed on a row whose interval lies wholly outside the band",
        "nlhinf/analysis/claims.py",
        'far = verdict in ("larger improvement", "smaller improvement", "not reproduced")',
        'far = verdict in ("not reproduced",)',
        ["tests/analysis/test_report.py"],
    ),
    (
        "min_seeds accepted one below the fewest seeds that reach the level",
        "nlhinf/analysis/claims.py",
        "if min_seeds < least:",
        "if min_seeds < least - 1:",
        ["tests/analysis/test_claims.py"],
    ),
]


# The seven survivors of issue 31 (each changed what a user reads, checked on a second clone, and passed the
# fast suite), then the boundary mutations that the same issue's search of the package's comparisons found;
# each is caught by a test that sits on the rule's edge. A mutation is kept here only if it changes an output
# a user reads: its comment says which.
MUTATIONS += [
    (
        # the tape's end and reason: a run past -max_error goes on (NL PD seed 0, max_error 1e-4: 8 ms -> 13 ms)
        "the small-batch state check reading min(e) instead of -min(e)",
        "nlhinf/loop/batch.py",
        "max(e) <= max_error and -min(e) <= max_error",
        "max(e) <= max_error and min(e) <= max_error",
        ["tests/loop/test_batch.py::test_a_negative_error_ends_the_run_exactly_past_max_error_on_either_path"],
    ),
    (
        # the RNL PID's xi (from gamma_g: the RM-10's 413.8 -> 345.5), so its robust term and every RNL PID number
        "gamma_g without the Coulomb friction of the box",
        "nlhinf/control/bounds.py",
        "gamma_g=gamma_g + coulomb,",
        "gamma_g=gamma_g,",
        ["tests/control/test_bounds.py::test_gamma_g_carries_the_coulomb_friction_of_the_box_on_the_rm10"],
    ),
    (
        # the imported arm's MJCF and so its M(q), every run of it and the card's numbers
        "a turned inertial frame's products of inertia turned the wrong way (R^T I R)",
        "nlhinf/app/robot_import.py",
        "m = rot @ tensor @ rot.T",
        "m = rot.T @ tensor @ rot",
        [
            "tests/app/test_robot_import.py::"
            "test_a_turned_inertial_frame_with_products_of_inertia_is_r_i_r_transpose_in_the_body_frame"
        ],
    ),
    (
        # the starter scenario's R (and so every controller's gains on an imported arm)
        "the scalar 1 kHz rule's R written as w_u instead of w_u^2",
        "nlhinf/app/robot_import.py",
        'float(f"{wu * wu:.6g}")',
        'float(f"{wu:.6g}")',
        ["tests/app/test_robot_import.py::test_the_scalar_rules_r_is_the_square_of_its_weight"],
    ),
    (
        # the verdict table: 4 of 8 failing runs read "reproduced"
        "a fails claim reproduced at k >= n / 2 instead of k > n / 2",
        "nlhinf/analysis/claims.py",
        'verdict = "reproduced" if n and k > n / 2 else "not reproduced"',
        'verdict = "reproduced" if n and k >= n / 2 else "not reproduced"',
        ["tests/analysis/test_report.py::test_a_fails_claim_is_reproduced_when_more_than_half_of_the_runs_fail"],
    ),
    (
        # the robustness summary table: 1 of 10 failing ends the tolerated walk
        "the tolerance rule failing at >= 10 % instead of > 10 %",
        "nlhinf/analysis/robustness.py",
        "if runs and failed / runs > TOLERATED_FAILURE:",
        "if runs and failed / runs >= TOLERATED_FAILURE:",
        [
            "tests/analysis/test_robustness.py::"
            "test_a_level_is_tolerated_up_to_ten_percent_failing_and_below_twice_the_median_peak"
        ],
    ),
    (
        # the recording a user views: a 50 kHz run's /tf every 0.2 ms between joint states 1 ms apart, out of order
        "/tf indices without the recording stride",
        "nlhinf/sweep/recording.py",
        "np.arange(0, len(tape.t), tf_every * stride)",
        "np.arange(0, len(tape.t), tf_every)",
        [
            "tests/sweep/test_recording.py::"
            "test_a_50_khz_recordings_link_poses_are_every_tenth_recorded_sample_and_the_file_is_in_time_order"
        ],
    ),
    (
        # the tape's end and reason: a run whose error equals max_error is ended (the limit is inclusive)
        "the batch's per-run state check ending a run at |e| = max_error",
        "nlhinf/loop/batch.py",
        "over = np.abs(q - self.q_r[k]).max(axis=1) > max_error",
        "over = np.abs(q - self.q_r[k]).max(axis=1) >= max_error",
        ["tests/loop/test_batch.py::test_a_negative_error_ends_the_run_exactly_past_max_error_on_either_path"],
    ),
    (
        # the verdict table: a ratio claim with half its numerator runs diverged reads "not reproduced"
        "a ratio claim refused at half its numerator runs diverged instead of more than half",
        "nlhinf/analysis/claims.py",
        "if n_runs and k_div > n_runs / 2:",
        "if n_runs and k_div >= n_runs / 2:",
        [
            "tests/analysis/test_report.py::"
            "test_a_ratio_claim_whose_numerator_diverges_in_more_than_half_of_the_runs_is_not_reproduced"
        ],
    ),
    (
        # the robustness summary table: a median peak of exactly twice the plain one is tolerated
        "the tolerance rule's growth limit as > 2x instead of >= 2x",
        "nlhinf/analysis/robustness.py",
        "if peak >= TOLERATED_GROWTH * base:",
        "if peak > TOLERATED_GROWTH * base:",
        [
            "tests/analysis/test_robustness.py::"
            "test_a_level_is_tolerated_up_to_ten_percent_failing_and_below_twice_the_median_peak"
        ],
    ),
    (
        # the tape's end and reason: a command past -max_torque in a batch of one (any run of `nlhinf run`) goes on
        "the small-batch torque check reading min(tau) instead of -min(tau)",
        "nlhinf/loop/batch.py",
        "max(t) <= max_torque and -min(t) <= max_torque",
        "max(t) <= max_torque and min(t) <= max_torque",
        ["tests/loop/test_sim.py::test_a_command_ends_the_run_only_past_max_torque_at_either_sign"],
    ),
    (
        # the tape's end and reason: a command of exactly max_torque (a clipped law's ceiling) ends the run
        "the per-run torque check ending a run at |tau| = max_torque",
        "nlhinf/loop/batch.py",
        "bad = live & ~(peak <= max_torque)",
        "bad = live & ~(peak < max_torque)",
        ["tests/loop/test_sim.py::test_a_command_ends_the_run_only_past_max_torque_at_either_sign"],
    ),
    (
        # the verdict table: a bench of min_seeds = 6 seeds (--seeds 6) reads "too few seeds" on every ratio
        "min_seeds as more than a minimum (n <= min_seeds is too few)",
        "nlhinf/analysis/statistics.py",
        "if n < max(min_seeds, 2) or",
        "if n <= max(min_seeds, 2) or",
        [
            "tests/analysis/test_statistics.py::test_the_equivalence_rule_at_each_edge_of_its_band_of_one_and_of_min_seeds"
        ],
    ),
    (
        # the verdict table: an interval above the band whose upper end is a ratio of exactly 1 (a seed whose
        # two peaks are equal) reads "smaller improvement" though it shows none
        "an interval reaching one read as a smaller improvement",
        "nlhinf/analysis/statistics.py",
        'return "smaller improvement" if high < 1.0 else "not reproduced"',
        'return "smaller improvement" if high <= 1.0 else "not reproduced"',
        [
            "tests/analysis/test_statistics.py::test_the_equivalence_rule_at_each_edge_of_its_band_of_one_and_of_min_seeds"
        ],
    ),
    (
        # the starter scenario's R: an arm whose inertia scale rounds to 0.1 (a spread of about 10) gets the
        # per-joint R instead of the scalar one
        "the per-joint rule taken at a spread of exactly PER_JOINT_SPREAD",
        "nlhinf/app/robot_import.py",
        "joint_weight_scales(scenario, 1.0).min() * PER_JOINT_SPREAD < 1.0",
        "joint_weight_scales(scenario, 1.0).min() * PER_JOINT_SPREAD <= 1.0",
        [
            "tests/app/test_robot_import.py::test_the_per_joint_rule_starts_where_the_inertias_spread_more_than_ten_times"
        ],
    ),
    (
        # the worst-case table's failures and the robustness tolerance: 150 of 3000 periods saturated counts
        "a run failing at exactly 5 % of its periods saturated",
        "nlhinf/analysis/tables.py",
        "if run.diverged or sat > SATURATION_FAILURE:",
        "if run.diverged or sat >= SATURATION_FAILURE:",
        ["tests/analysis/test_report.py::test_a_run_fails_on_saturation_only_above_five_percent_of_its_periods"],
    ),
    (
        # import-robot --bench --payload 0 writes a scenario with a 0 kg pickup instead of one line and exit 2
        "a payload of 0 kg accepted",
        "nlhinf/app/bench_scenario.py",
        "math.isfinite(payload) and payload > 0)",
        "math.isfinite(payload) and payload >= 0)",
        [
            "tests/app/test_bench_scenario.py::test_a_payload_of_zero_or_not_a_positive_number_is_refused_before_anything"
        ],
    ),
    (
        # a scenario file or robustness level at a realism range's upper end (delay = 1000, noise = 0.1) refused
        "the realism ranges open at their upper end",
        "nlhinf/model/scenario.py",
        "if not (lo <= value <= hi) or",
        "if not (lo <= value < hi) or",
        ["tests/app/test_scenarios.py::test_each_realism_range_holds_its_ends_and_refuses_one_step_beyond"],
    ),
    (
        # robustness --axis deviation=5 on a +-20 % scenario runs plants with a parameter at zero
        "a deviation whose draw reaches zero accepted",
        "nlhinf/model/scenario.py",
        "0 <= u.deviation_scale * u.fraction < 1):",
        "0 <= u.deviation_scale * u.fraction <= 1):",
        ["tests/app/test_scenarios.py::test_the_run_size_and_the_deviation_limits_at_their_edges"],
    ),
    (
        # a run of exactly MAX_STEPS control periods (5000 s at 1 kHz) refused as too long
        "the run-size limit refusing MAX_STEPS itself",
        "nlhinf/model/scenario.py",
        "if steps > MAX_STEPS or",
        "if steps >= MAX_STEPS or",
        ["tests/app/test_scenarios.py::test_the_run_size_and_the_deviation_limits_at_their_edges"],
    ),
    (
        # the verdict table: an all-joints claim whose interval ends at a ratio of exactly 1 reads "reproduced"
        "the 'every joint < 1' claim taking an interval that reaches one",
        "nlhinf/analysis/claims.py",
        "better = sum(mi.high < 1.0 for mi in meds if mi.n >= 2)",
        "better = sum(mi.high <= 1.0 for mi in meds if mi.n >= 2)",
        ["tests/analysis/test_report.py::test_an_all_joints_claim_needs_each_joints_interval_strictly_below_one"],
    ),
    (
        # a scenario with gamma = w_u (R = 0.25 I, gamma = 0.5) gets a singular D instead of the one-line refusal
        "gamma allowed to equal sqrt(sigma_max(R))",
        "nlhinf/control/synthesis.py",
        "w.gamma**2 > sigma_max):",
        "w.gamma**2 >= sigma_max):",
        ["tests/control/test_synthesis.py::test_gamma_must_exceed_the_root_of_r_s_largest_eigenvalue_strictly"],
    ),
    (
        # make_design on weights with R = 0 or a zero on its diagonal (the Python API: a file's R is refused
        # earlier) gets a singular inverse's traceback instead of the one-line refusal
        "R with a zero eigenvalue taken as positive definite",
        "nlhinf/control/synthesis.py",
        "if _min_eig(w.R) <= 0:",
        "if _min_eig(w.R) < 0:",
        ["tests/control/test_synthesis.py::test_inadmissible_weights_are_refused_with_the_failed_condition"],
    ),
    (
        # a file whose step starts at the run's end is accepted (a disturbance that never acts) instead of refused
        "a disturbance at the run's end taken as within the run",
        "nlhinf/app/scenario_files.py",
        "        if start >= duration:",
        "        if start > duration:",
        ["tests/app/test_scenarios.py::test_a_files_event_times_torques_offsets_and_printed_alpha_at_their_edges"],
    ),
    (
        # a file with printed bounds alpha = 1 loads (its RNL PID is refused only later, at design) instead of the
        # file's one-line refusal
        "printed bounds with alpha = 1 accepted",
        "nlhinf/app/scenario_files.py",
        'if not bounds["alpha"] < 1:',
        'if bounds["alpha"] > 1:',
        ["tests/app/test_scenarios.py::test_a_files_event_times_torques_offsets_and_printed_alpha_at_their_edges"],
    ),
    (
        # `--first-seed 9223372036854775807 --seeds 1` (the largest seed itself) refused in one line
        "the seed range refusing a last seed equal to the largest",
        "nlhinf/app/pipeline.py",
        "if first + n - 1 > MAX_SEED:",
        "if first + n - 1 >= MAX_SEED:",
        ["tests/app/test_cli.py::test_the_option_ranges_hold_their_ends_and_refuse_one_step_beyond"],
    ),
    (
        # `--seeds 100000`, `--workers 256`, `--seed 2^63 - 1` refused: every integer option open at its top
        "the integer options' ranges open at their upper end",
        "nlhinf/app/cli.py",
        "if not lo <= value <= hi:",
        "if not lo <= value < hi:",
        ["tests/app/test_cli.py::test_the_option_ranges_hold_their_ends_and_refuse_one_step_beyond"],
    ),
    (
        # `robustness --axis noise=<50 levels>` (MAX_AXIS_LEVELS itself) refused in one line
        "an axis of MAX_AXIS_LEVELS levels refused",
        "nlhinf/analysis/robustness.py",
        "if not 0 < len(levels) <= MAX_AXIS_LEVELS:",
        "if not 0 < len(levels) < MAX_AXIS_LEVELS:",
        [
            "tests/analysis/test_robustness.py::test_an_axis_level_at_the_edge_of_its_range_is_taken_and_one_step_beyond_refused"
        ],
    ),
    (
        # import-robot --bench: a joint with equal room each way (home mid-range) moves down instead of up
        "the bench move's tie between up and down going down",
        "nlhinf/app/bench_scenario.py",
        "np.where(up >= down, size, -size)",
        "np.where(up > down, size, -size)",
        [
            "tests/app/test_bench_scenario.py::test_a_move_is_capped_at_its_largest_and_kept_a_tenth_of_the_range_inside_the_limits"
        ],
    ),
    (
        # `nlhinf check`'s finding and import-robot's warning: a torque limit equal to the gravity torque is
        # reported as unable to hold the arm
        "the gravity-torque finding at a limit equal to the torque",
        "nlhinf/design/sanity.py",
        "for i in np.flatnonzero(excess[worst, np.arange(robot.n)] > 0):",
        "for i in np.flatnonzero(excess[worst, np.arange(robot.n)] >= 0):",
        ["tests/design/test_sanity.py::test_a_torque_limit_is_a_finding_strictly_below_the_gravity_torque"],
    ),
    (
        # `nlhinf check`'s armature finding at an armature of exactly half of M_ii
        "the armature finding at exactly ARMATURE_SHARE of M_ii",
        "nlhinf/design/sanity.py",
        "np.flatnonzero(armature > bound)",
        "np.flatnonzero(armature >= bound)",
        ["tests/design/test_sanity.py::test_the_armature_rule_at_its_boundary"],
    ),
    (
        # the recording of a 1.4 kHz run holds every sample (1.4 kHz) and a 2.5 kHz run's 1.25 kHz, above the
        # documented 1 kHz (the bug this boundary test found, fixed)
        "the recording stride rounded to the nearest instead of up",
        "nlhinf/sweep/recording.py",
        "stride = max(1, int(np.ceil(tape.control_rate / max_rate)))",
        "stride = max(1, int(np.round(tape.control_rate / max_rate)))",
        ["tests/sweep/test_recording.py::test_a_recording_is_never_denser_than_max_rate"],
    ),
    (
        # the bounds (and so the RNL PID's xi) of a box of 8 parameters at the default 256 vertices: a random
        # sample of the box (repeats, missed vertices) instead of every vertex
        "the box walked whole only below the vertex limit",
        "nlhinf/control/bounds.py",
        "    if 2**p <= limit:",
        "    if 2**p < limit:",
        ["tests/control/test_bounds.py::test_the_box_is_walked_whole_up_to_the_vertex_limit_itself"],
    ),
    (
        # report.md's sensitivity table and plot: a bench of 4 seeds shows none
        "the sensitivity ranking refused at four finished seeds",
        "nlhinf/analysis/tables.py",
        "if keep.sum() < 4 or",
        "if keep.sum() <= 4 or",
        ["tests/analysis/test_report.py::test_the_sensitivity_ranking_needs_four_finished_seeds"],
    ),
    (
        # report.md's win-rate table: a seed where both controllers reach the same peak counts as a win for each
        "a tie counted as a win",
        "nlhinf/analysis/tables.py",
        "wins += bool(np.isfinite(x) and (np.isnan(y) or x < y))",
        "wins += bool(np.isfinite(x) and (np.isnan(y) or x <= y))",
        ["tests/analysis/test_report.py::test_a_tie_is_a_win_for_neither_and_two_divergences_are_no_contest"],
    ),
    (
        # a scenario whose quintic lasts 1e-300 s loads, runs and "diverges" at t = 0 (exit 0) instead of one line
        "validate without the reference's finiteness check",
        "nlhinf/model/scenario.py",
        "    _check_reference(scenario.reference, scenario.timing)\n",
        "",
        ["tests/app/test_scenarios.py::test_a_reference_that_is_not_finite_on_the_run_is_refused_in_one_line"],
    ),
    (
        # `check --rule`: a scenario at the rule's own R (e.g. 1.21 I for w_u = 1.1) told its R is below the rule's
        # (the bug this boundary test found, fixed)
        "the R-below-the-rule clause against w_u^2 unrounded",
        "nlhinf/analysis/stability_check.py",
        'eigvalsh(scenario.weights.R).min() < float(f"{wu**2:.6g}")',
        "eigvalsh(scenario.weights.R).min() < wu**2",
        ["tests/app/test_cli_run_view.py::test_check_rule_calls_r_below_the_rule_only_below_the_r_the_rule_writes"],
    ),
    (
        # `bench --executor dask --scheduler tcp://host:65536` tries to connect to a port that does not exist
        # instead of the one-line "not a scheduler address"
        "a scheduler port of 65536 taken as an address",
        "nlhinf/sweep/executor.py",
        "not 0 < int(match.group(3)) < 65536:",
        "not 0 < int(match.group(3)) <= 65536:",
        ["tests/sweep/test_executor.py::test_a_scheduler_port_is_taken_from_1_to_65535"],
    ),
    (
        "the cross-robot ordering reads an interval's lower end for 'holds' (docs/arms.md's ordering column)",
        "nlhinf/analysis/tables.py",
        'said.append("–" if n == 0 else "holds" if high < 1 else "reversed" if low > 1 else "not shown")',
        'said.append("–" if n == 0 else "holds" if low < 1 else "reversed" if low > 1 else "not shown")',
        ["tests/app/test_arms.py::test_the_ordering_is_decided_on_the_intervals_numbers_at_any_seed_count"],
    ),
    (
        "a band stopped at one taken as inclusive (an interval reaching one, no improvement, reads reproduced)",
        "nlhinf/analysis/statistics.py",
        "return high < b if b == 1.0 else high <= b",
        "return high <= b",
        [
            "tests/analysis/test_statistics.py::test_an_interval_reaching_one_never_reads_reproduced_on_a_band_stopped_at_one"
        ],
    ),
    (
        # found by an independent measure (issue 31): every metric of a run with a payload moves
        "the payload cube's inertia halved (m s^2 / 12 about each axis)",
        "nlhinf/model/plant.py",
        "m.body_inertia[b] = payload.mass * payload.size**2 / 6.0",
        "m.body_inertia[b] = payload.mass * payload.size**2 / 12.0",
        ["tests/model/test_plant.py::test_a_payload_is_a_uniform_cube_on_its_carrier_and_detaching_restores_it"],
    ),
    (
        # found by an independent measure (issue 31): a run needing all the free memory is not refused
        "a run refused only above all the memory available, not half",
        "nlhinf/sweep/bench.py",
        "if free is not None and need > free / 2:",
        "if free is not None and need > free:",
        ["tests/sweep/test_bench.py::test_a_run_is_refused_at_more_than_half_the_memory_available_and_taken_at_half"],
    ),
    (
        # found by a second independent set (issue 31): a scenario file with blend = 0.5 refused in one line
        "the smoothed trapezoid's blend refused at its upper end 0.5",
        "nlhinf/model/trajectories.py",
        "if not 0 < self.blend <= 0.5:",
        "if not 0 < self.blend < 0.5:",
        ["tests/model/test_trajectories.py::test_a_blend_of_one_half_is_the_largest_taken_and_is_all_ramp"],
    ),
    (
        # found by a second independent set (issue 31): a run of one control period refused in one line
        "a run of exactly one control period taken as shorter than one",
        "nlhinf/model/scenario.py",
        "    if timing.steps < 1:",
        "    if timing.steps <= 1:",
        ["tests/app/test_scenarios.py::test_the_run_size_and_the_deviation_limits_at_their_edges"],
    ),
    (
        # found by a second independent set (issue 31): tau_dist and every metric after the second step
        "a second step torque on a joint replacing the first instead of adding to it",
        "nlhinf/loop/batch.py",
        "dist_now[j] += torque",
        "dist_now[j] = torque",
        ["tests/loop/test_batch.py::test_two_steps_on_one_joint_add_up_from_the_second_ones_start"],
    ),
    (
        # found by a second independent set (issue 31): converge's cheapest setting and its table's mark
        "a candidate exactly at the convergence tolerance taken as outside it",
        "nlhinf/sweep/converge.py",
        "if self.worst(c) <= tolerance]",
        "if self.worst(c) < tolerance]",
        ["tests/sweep/test_converge.py::test_a_candidate_exactly_at_the_tolerance_is_within_it"],
    ),
    (
        # found by a second independent set (issue 31): the claims table's distance column
        "an interval past both band ends by the same amount named past the lower end",
        "nlhinf/analysis/statistics.py",
        "if over >= under else",
        "if over > under else",
        ["tests/analysis/test_statistics.py::test_an_interval_past_both_ends_by_the_same_amount_is_past_the_upper_end"],
    ),
    (
        # found by a second independent set (issue 31): a step torque of exactly the runaway torque refused
        "a scenario number's range open at its upper end",
        "nlhinf/app/scenario_files.py",
        "(hi is not None and value > hi)",
        "(hi is not None and value >= hi)",
        ["tests/app/test_scenarios.py::test_a_files_event_times_torques_offsets_and_printed_alpha_at_their_edges"],
    ),
]


# Issue 33: the built-in laws run in compiled kernels (nlhinf/control/kernels.py) and the numpy path is the
# reference they are held to. The numpy path's mutations above are caught by the tests that compare the two
# paths (tests/control/test_controllers.py); these four are the same faults in the kernels, caught by the tests that
# caught them in the numpy path.
MUTATIONS += [
    (
        "kernel: integral updated before the torque as well as after",
        "nlhinf/control/kernels.py",
        "        _error_state(q, qd, q_r, qd_r, x, i)\n        _mv(K, x[i], v[i])",
        "        _error_state(q, qd, q_r, qd_r, x, i)\n        _integrate(x, Ts, i)\n        _mv(K, x[i], v[i])",
        ["tests/control/test_controllers.py::test_the_integral_enters_the_torque_one_period_late"],
    ),
    (
        "kernel: sign of Delta v flipped",
        "nlhinf/control/kernels.py",
        "scale = -xi / (wn if wn >= eps else eps)",
        "scale = xi / (wn if wn >= eps else eps)",
        ["tests/loop/test_sim.py"],
    ),
    (
        "kernel: RNL PID with phi = 'ed' reading e instead of ed",
        "nlhinf/control/kernels.py",
        "np.sqrt(_dot(xi_row[:n], xi_row[:n]))",
        "np.sqrt(_dot(xi_row[n : 2 * n], xi_row[n : 2 * n]))",
        ["tests/loop/test_batch.py::test_the_batched_rnl_pid_with_phi_ed_gives_the_reference_numbers"],
    ),
    (
        "kernel: computed torque multiplying T1^-1 and M in the wrong order (non-scalar T1)",
        "nlhinf/control/kernels.py",
        "    _mv(T1_inv, y[:, 0], y[:, 2])\n    _mv(M, y[:, 2], y[:, 0])",
        "    _mv(M, y[:, 0], y[:, 2])\n    _mv(T1_inv, y[:, 2], y[:, 0])",
        ["tests/loop/test_batch.py::test_the_batched_computed_torque_with_a_non_scalar_t1_gives_the_reference_numbers"],
    ),
]


# The survivors of issue 31's third fresh set (24 one-line bugs written from nlhinf/ alone by a reviewer who had
# read no test; 18 of 24 caught by make test before these tests): each changes what a user reads
# for the input its comment names, and is caught by the test written for it.
MUTATIONS += [
    (
        # rm10_rule_no_cint's NL PID and RNL PID torques, numbers and check radii (C T2 e dropped with C T3 int e)
        "the ablation without C T3 int e also dropping C T2 e",
        "nlhinf/control/design.py",
        "T[:, 2 * T.shape[0] :] = 0.0",
        "T[:, T.shape[0] :] = 0.0",
        [
            "tests/loop/test_batch.py::test_the_core_without_the_integrals_coriolis_part_gives_the_reference_loops_numbers"
        ],
    ),
    (
        # converge's table: each candidate's difference, and so which setting is the cheapest converged one
        "converge's difference relative to the candidate's peak, not the reference's",
        "nlhinf/sweep/converge.py",
        "d = float(np.max(np.abs(peak - ref_peak) / np.abs(ref_peak)))",
        "d = float(np.max(np.abs(peak - ref_peak) / np.abs(peak)))",
        [
            "tests/sweep/test_converge.py::test_a_candidates_difference_is_relative_to_the_references_peak_joint_by_joint"
        ],
    ),
    (
        # import-robot of an MJCF with forcerange="-5 8": the card's torque limit 8 instead of 5 N m
        "an asymmetric forcerange imported as its larger side",
        "nlhinf/app/robot_import.py",
        "float(np.abs(model.actuator_forcerange[a]).min())",
        "float(np.abs(model.actuator_forcerange[a]).max())",
        ["tests/app/test_robot_sources.py::test_every_mujoco_actuator_kind_maps_to_the_torque_limit_the_physics_means"],
    ),
    (
        # bench/compare/robustness/baseline --workers 0 (one per core, as documented): exit 2
        "--workers 0 refused",
        "nlhinf/app/cli.py",
        "WORKERS = _int_in(0, 256)",
        "WORKERS = _int_in(1, 256)",
        ["tests/app/test_cli.py::test_the_option_ranges_hold_their_ends_and_refuse_one_step_beyond"],
    ),
    (
        # the RM-10 results page's "at the wrist" span, once joint 4 is at one of its ends
        "the RM-10 wrist span read from joints 5 and 6 only",
        "nlhinf/app/prose.py",
        "    wrist = r[3:]\n",
        "    wrist = r[4:]\n",
        ["tests/app/test_docs.py::test_the_rm10_wrist_span_is_read_from_each_wrist_joint_the_first_one_included"],
    ),
    (
        # robustness.json's ci_high and the profile figure's band: the interval collapsed onto its lower end
        "a profile cell's ci_high written as its ci_low",
        "nlhinf/analysis/robustness.py",
        "ci_high=[float(s[2]) for s in stats],",
        "ci_high=[float(s[1]) for s in stats],",
        [
            "tests/analysis/test_robustness.py::test_a_cells_median_and_interval_are_the_order_statistics_of_its_runs_peaks"
        ],
    ),
]


# The survivors of issue 31's fourth fresh set (25 one-line bugs written from nlhinf/ alone by a reviewer who had
# read no test; 18 of 25 caught by make test at 1dcfb35, before these tests): each changes what a user reads for
# the input its comment names, and is caught by the test written for it.
MUTATIONS += [
    (
        # a reference with delay > 0 starts part-way through its move instead of resting until the delay
        "a reference delay shifting the wave earlier instead of later",
        "nlhinf/model/trajectories.py",
        "t = np.asarray(t, dtype=float)[:, None] - self.delay",
        "t = np.asarray(t, dtype=float)[:, None] + self.delay",
        ["tests/model/test_trajectories.py"],
    ),
    (
        # a plugin subclassing the linear PID becomes a baseline: extra "X / my_pid" rows in every ratio table
        "a subclass of the linear PID inheriting its place as the paper's baseline",
        "nlhinf/control/registry.py",
        'for attr in ("colour", "extends", "baseline"):',
        'for attr in ("colour", "extends"):',
        [
            "tests/control/test_plugins.py::test_a_subclass_of_a_built_in_inherits_its_law_but_not_its_name_colour_or_place_in_the_paper"
        ],
    ),
    (
        # compare two_link_paper_bounds --controllers pid runs the file's RNL PID instead
        "a scenario's [bench] controllers overriding --controllers",
        "nlhinf/sweep/bench.py",
        "controllers or sc.bench.controllers or CONTROLLERS",
        "sc.bench.controllers or controllers or CONTROLLERS",
        ["tests/sweep/test_bench_controllers.py"],
    ),
    (
        # bench --overwrite leaves the recordings of seeds 10000 and above beside the new sweep's
        "--overwrite's recording pattern matching four-digit seeds only",
        "nlhinf/sweep/journal.py",
        'RECORDING = re.compile(r"[^/]+-seed[0-9]{4,}\\.mcap")',
        'RECORDING = re.compile(r"[^/]+-seed[0-9]{4}\\.mcap")',
        [
            "tests/sweep/test_results_folder.py::test_overwrite_removes_what_nlhinf_wrote_and_keeps_the_users_files_in_the_folder"
        ],
    ),
    (
        # a plain `check two_link` (4 seeds, no --vertices) prints no boundary-layer table
        "check's layer table only with both seeds and --vertices",
        "nlhinf/analysis/stability_check.py",
        "if options.seeds or options.vertices else ()",
        "if options.seeds and options.vertices else ()",
        ["tests/analysis/test_stability_check.py"],
    ),
    (
        # bench and compare stay silent on seeds the layer check predicts to chatter or to be marginal
        "the layer warning only for seeds predicted to diverge",
        "nlhinf/app/pipeline.py",
        'if v.verdict != "stable"}',
        'if v.verdict == "diverges"}',
        ["tests/app/test_pipeline.py::test_every_seed_the_layer_check_does_not_call_stable_is_warned_about"],
    ),
    (
        # baseline --check exits 0 though a ratio that had no finished seed now has a number
        "baseline --check skipping every ratio that was null in the baseline",
        "nlhinf/app/regression.py",
        "if b is None and c is None:",
        "if b is None:",
        [
            "tests/app/test_regression.py::test_a_ratio_that_had_no_finished_seed_is_a_regression_only_once_it_has_a_number"
        ],
    ),
]


# The survivors of issue 31's fifth fresh set (25 one-line bugs written from nlhinf/ alone by a reviewer who had
# read no test; 21 of 25 caught by make test at 8e6b288, before these tests): each changes what a user reads for
# the input its comment names, and is caught by the test written for it.
MUTATIONS += [
    (
        # check rm10_rule's boundary-layer table: seed 0's excess 10.020 -> 5.512, every peak |e| moves
        "boundary layer adding the plant's Coulomb friction instead of subtracting it",
        "nlhinf/design/boundary_layer.py",
        "unmodelled = Nh[None] - N + tau_d[None] - fc[:, None, :] * np.sign(qd)[None]",
        "unmodelled = Nh[None] - N + tau_d[None] + fc[:, None, :] * np.sign(qd)[None]",
        [
            "tests/design/test_boundary_layer.py::"
            "test_the_reduced_models_unmodelled_acceleration_is_the_plants_own_friction_included"
        ],
    ),
    (
        # run two_link --controller pid: steady_state_error 2.58e-05 -> -1.21e-05 (a signed mean)
        "steady-state error the mean of e instead of |e|",
        "nlhinf/loop/metrics.py",
        "    return np.abs(tape.e[mask]).mean(axis=0)",
        "    return tape.e[mask].mean(axis=0)",
        ["tests/loop/test_metrics.py::test_the_error_metrics_of_a_mirrored_error_are_the_same"],
    ),
    (
        # import-robot of a URDF joint without <axis>: the arm turns about z instead of URDF's default x
        "URDF joint's default axis read as MJCF's (0 0 1)",
        "nlhinf/app/robot_import.py",
        '3, "1 0 0", f"{where} axis")',
        '3, "0 0 1", f"{where} axis")',
        ["tests/app/test_robot_import.py::test_a_urdf_joint_without_its_axis_turns_about_x"],
    ),
    (
        # a Ctrl-C while summary.json is written leaves .summary.json.PID.partial beside it
        "atomic write cleaning up after an Exception only, not a Ctrl-C",
        "nlhinf/atomic.py",
        "    except BaseException:\n        tmp.unlink(missing_ok=True)",
        "    except Exception:\n        tmp.unlink(missing_ok=True)",
        ["tests/test_atomic.py"],
    ),
]


# The survivors of issue 31's sixth fresh set (20 one-line bugs by another reviewer who had read no test; 14 of 20
# caught by make test at 018014b, before these tests), each caught by the test written for it.
MUTATIONS += [
    (
        # a run of 1.001 s at 1 kHz ends a period early (1000.9999999999999 periods cut to 1000)
        "a run's periods cut instead of rounded",
        "nlhinf/model/scenario.py",
        "        return int(round(self.duration * self.control_rate))",
        "        return int(self.duration * self.control_rate)",
        ["tests/model/test_scenario.py"],
    ),
    (
        # torque noise without a lag: the recorded command tau carries the noise, the delay line reads it again
        "the motors' torque a view of the command tape (no lag)",
        "nlhinf/loop/parts.py",
        "            out = u.copy()",
        "            out = u",
        ["tests/loop/test_conventions.py::test_torque_noise_without_a_lag_leaves_the_command_tape_as_it_is"],
    ),
    (
        # a 300 Hz recording's stamps a nanosecond early on a third of its samples
        "recording stamps cut to the nanosecond instead of rounded",
        "nlhinf/sweep/recording.py",
        "    stamps = np.round(tape.t * 1e9).astype(np.int64)[rows]",
        "    stamps = (tape.t * 1e9).astype(np.int64)[rows]",
        ["tests/sweep/test_recording.py::test_each_stamp_is_its_samples_time_to_the_nearest_nanosecond"],
    ),
    (
        # report.md's ratios figure loses every pair with one diverged seed
        "the ratios figure keeping only pairs finite on every seed",
        "nlhinf/analysis/report.py",
        "    ratios = {k: v for k, v in ratios.items() if np.isfinite(v).any()}",
        "    ratios = {k: v for k, v in ratios.items() if np.isfinite(v).all()}",
        [
            "tests/analysis/test_report.py::"
            "test_the_ratios_figure_keeps_a_pair_with_one_finished_seed_and_drops_one_with_none"
        ],
    ),
    (
        # a scenario randomising a subset of parameters gets bounds over all of them (another RNL PID design)
        "the bound box over all parameters by default, not the randomised ones",
        "nlhinf/app/scenario_files.py",
        'ut._get("bound_parameters", names), "uncertainty.bound_parameters")',
        'ut._get("bound_parameters", "all"), "uncertainty.bound_parameters")',
        ["tests/app/test_scenarios.py::test_the_bound_box_spans_the_randomised_parameters_unless_it_names_its_own"],
    ),
    (
        # a derived file without a name takes its base's name in every table and folder
        "a derived scenario keeping its base's name",
        "nlhinf/app/scenario_files.py",
        '    base = {k: v for k, v in base.items() if k not in ("name", "description")}',
        '    base = {k: v for k, v in base.items() if k not in ("description",)}',
        ["tests/app/test_scenarios.py::test_a_derived_file_names_and_describes_itself_not_as_its_base"],
    ),
]


# Issue 31's seventh fresh set: 26 one-line bugs written from nlhinf/ alone by two reviewers who had read no test
# (20, then 6 in files the first did not reach); all 26 caught by make test at 372d4ab. The 21 not already listed
# above (five repeat entries of this file: the quintic's T**2, the hold's Ts**2/2, the /tf quaternion order, the
# stamps' rounding, diverged runs in a comparison) are kept here, each with the output its reviewer's demo showed
# changing and the test that failed first.
MUTATIONS += [
    (
        # F1: the NL PID's peak error on two_link seed 0 7.77e-3 -> 5.69e-3 rad (compiled path only)
        "the compiled kernels' integral state sums the velocity error ed instead of the position error e",
        "nlhinf/control/kernels.py",
        "        x[i, 2 * n + j] += Ts * x[i, n + j]",
        "        x[i, 2 * n + j] += Ts * x[i, j]",
        ["tests/control/test_controllers.py::test_the_integral_enters_the_torque_one_period_late"],
    ),
    (
        # F2: the RNL PID's peaks move (1.03e-3 -> 1.41e-3 rad, two_link seed 0): xi no longer covers gravity
        "the RNL PID kernel's phi without its constant gamma_g term",
        "nlhinf/control/kernels.py",
        "        phi = g_v * (s * s) + g_d * s + g_g\n",
        "        phi = g_v * (s * s) + g_d * s\n",
        ["tests/control/test_controllers.py", "tests/loop/test_batch.py"],
    ),
    (
        # F3: `check` prints M_bar 0.161 for 6.23 (the 2-link): the RNL PID's bound and its layer change
        "M_bar >= sup ||M^-1|| is taken from the largest eigenvalue of M instead of the smallest",
        "nlhinf/control/bounds.py",
        "M_bar = max(M_bar, float((1.0 / np.linalg.eigvalsh(Ms).min(axis=-1)).max()))",
        "M_bar = max(M_bar, float((1.0 / np.linalg.eigvalsh(Ms).max(axis=-1)).max()))",
        ["tests/control/test_bounds.py"],
    ),
    (
        # F4: `check`'s layer eigenvalue at x = 0: 0.999592 -> 0.999395
        "RNLPID.layer_gain drops the layer scale c",
        "nlhinf/control/controllers.py",
        "return K + ((xi0 / design.epsilon) * design.layer_scale)[:, None, None] * P[:, :n, :]",
        "return K + (xi0 / design.epsilon)[:, None, None] * P[:, :n, :]",
        ["tests/design/test_stability.py::test_shipped_1khz_weights_and_epsilon_follow_the_rule"],
    ),
    (
        # F5: summary.json's rms_error 2.13e-3 -> 0 (joint 1)
        "rms_error averages over the joints",
        "nlhinf/loop/metrics.py",
        "return np.sqrt(np.mean(tape.e**2, axis=0)) if len(tape.t) else _nan(tape)",
        "return np.sqrt(np.mean(tape.e**2, axis=1)) if len(tape.t) else _nan(tape)",
        ["tests/sweep/test_recording.py::test_summary_numbers_match_the_mcap_contents"],
    ),
    (
        # F6: the torque-variation column 68.8 -> 6.29e4, joint 2 NaN
        "torque_variation differences the torque across joints",
        "nlhinf/loop/metrics.py",
        "return np.abs(np.diff(tape.tau, axis=0)).sum(axis=0) if len(tape.t) > 1 else _nan(tape)",
        "return np.abs(np.diff(tape.tau)).sum(axis=0) if len(tape.t) > 1 else _nan(tape)",
        ["tests/app/test_docs.py::test_docs_rewrites_the_blocks_of_every_page_and_nothing_around_them"],
    ),
    (
        # F7: the differenced velocity is always 0: the peak error 7.5e-3 -> 0.25 rad
        "Sensing keeps a view of the measurement buffer as the previous position",
        "nlhinf/loop/parts.py",
        "self._q_prev = qm.copy()",
        "self._q_prev = qm",
        ["tests/loop/test_sim.py::test_sensing_models_measure_what_they_say"],
    ),
    (
        # F9: the RM-10's trapezoid drops to its start for one sample: peak error 6.2e-3 -> 0.30 rad
        "the smoothed trapezoid's upper hold excludes its first instant",
        "nlhinf/model/trajectories.py",
        "up = (tp >= Tm) & (tp < Tm + Th)",
        "up = (tp > Tm) & (tp < Tm + Th)",
        ["tests/model/test_rm10.py::test_nl_pid_and_rnl_pid_stay_bounded_and_nl_pd_settles_worse"],
    ),
    (
        # F11: `check --rule`: w_u 0.091 -> 0.09, R 0.008281 -> 0.0081
        "the design rules round their R and epsilon to the nearest two digits instead of up",
        "nlhinf/design/checked.py",
        "return math.ceil(x / 10**e - 1e-9) * 10**e",
        "return round(x / 10**e) * 10**e",
        ["tests/app/test_docs.py::test_the_exponent_studys_file_is_what_its_script_writes"],
    ),
    (
        # F12: a resumed bench reads no runs back from a mended journal ([0, 1] -> [])
        "mending a torn journal cuts one byte too many",
        "nlhinf/sweep/journal.py",
        "start -= len(block) - cut - 1",
        "start -= len(block) - cut",
        ["tests/sweep/test_resume.py::test_a_torn_last_line_is_dropped_before_the_next_row_is_appended"],
    ),
    (
        # F15: the CVaR 10 % column 0.0114 -> 0.0118
        "CVaR's tail size truncates level * n instead of rounding it up",
        "nlhinf/analysis/statistics.py",
        "k = max(1, int(np.ceil(level * len(v))))",
        "k = max(1, int(level * len(v)))",
        ["tests/analysis/test_pinned_statistics.py::test_cvar_averages_the_ceiling_of_level_times_n_worst_values"],
    ),
    (
        # F16: the median intervals' upper ends one rank low
        "the median's order-statistic interval takes x_(n-k) instead of x_(n-k+1) for its upper end",
        "nlhinf/analysis/statistics.py",
        "float(v[k - 1]), float(v[n - k]), coverage, n, k)",
        "float(v[k - 1]), float(v[n - k - 1]), coverage, n, k)",
        ["tests/analysis/test_statistics.py::test_median_interval_leaves_out_nans_and_reads_the_ranks"],
    ),
    (
        # F18: a scenario without [robust] phi designs another RNL PID (peak 1.0284e-3 -> 1.0304e-3 rad)
        "a scenario without [robust] phi gets phi on the velocity error ed instead of the documented default ",
        "nlhinf/app/scenario_files.py",
        'phi = rt.string("phi", "qd", choices=PHI_VELOCITIES)',
        'phi = rt.string("phi", "ed", choices=PHI_VELOCITIES)',
        [
            "tests/app/test_scenario_defaults.py::test_a_file_that_leaves_a_field_out_reads_its_documented_default[Robust.phi]"
        ],
    ),
    (
        # F19: the panda card's runaway torque 43500 -> 44000 N m
        "import-robot rounds the card's runaway torque to two significant digits instead of three",
        "nlhinf/app/robot_import.py",
        'return float(f"{500 * top:.3g}"), f"500 times',
        'return float(f"{500 * top:.2g}"), f"500 times',
        ["tests/app/test_robot_import.py::test_a_shipped_arm_is_what_import_robot_writes_from_its_carried_urdf[panda]"],
    ),
    (
        # F20: `--rate 0` ends in a ZeroDivisionError traceback, exit 1, instead of one line and exit 2
        "--rate accepts 0 Hz",
        "nlhinf/app/cli.py",
        "if not (math.isfinite(value) and 0 < value <= 1e7):",
        "if not (math.isfinite(value) and 0 <= value <= 1e7):",
        ["tests/app/test_cli.py::test_the_option_ranges_hold_their_ends_and_refuse_one_step_beyond"],
    ),
    (
        # G1: `check arm_ur5` finds 6 joints that cannot hold the arm (0 without the bug)
        "the physics sanity check measures the distance below the lower torque limit as G - lo instead of lo ",
        "nlhinf/design/sanity.py",
        "excess = np.maximum(G - hi, lo - G)",
        "excess = np.maximum(G - hi, G - lo)",
        ["tests/app/test_cli.py::test_check_prints_a_finding_where_the_motors_cannot_hold_the_arm"],
    ),
    (
        # G2: the rate axis walked from its lowest level: every controller tolerates 'none'
        "the robustness summary walks the control-rate axis in the wrong order",
        "nlhinf/analysis/robustness.py",
        "return sorted(others, reverse=axis in _DESCENDING)",
        "return sorted(others, reverse=axis in REALISM_DESCENDING)",
        ["tests/analysis/test_robustness.py::test_the_tolerated_level_walks_outwards_from_the_plain_scenario"],
    ),
    (
        # G3: converge announces 72 runs for 80
        "the converge plan counts the runs of the candidates only",
        "nlhinf/sweep/converge.py",
        "runs = runs_per_setting * len(settings)",
        "runs = runs_per_setting * len(candidates)",
        ["tests/sweep/test_converge.py::test_converge_announces_its_runs_and_force_evaluations_before_any_work"],
    ),
    (
        # G4: DIVERGED at 1.4190 s for 1.4180 s, the peak above max_error kept
        "a run ended by the tracking-error check keeps the offending sample: its length",
        "nlhinf/loop/batch.py",
        "self._end(i, k, why, state_joint(q[i], qd[i], self.q_r[k]))",
        "self._end(i, k + 1, why, state_joint(q[i], qd[i], self.q_r[k]))",
        ["tests/loop/test_batch.py::test_runs_that_end_leave_the_batch_with_the_reference_sample_and_reason"],
    ),
    (
        # G5: the NL PD designed with the integral weight: its peaks are the NL PID's
        "Weights.without_integral keeps Q3",
        "nlhinf/model/weights.py",
        "return replace(self, Q3=z, Q13=z, Q23=z, S3=z)",
        "return replace(self, Q13=z, Q23=z, S3=z)",
        ["tests/control/test_synthesis.py::test_weights_without_integral_give_nl_pd"],
    ),
    (
        # G6: the win rates 1/15 -> 0/14 where one NL PID run diverged
        "the win-rate table skips every seed where either controller diverged",
        "nlhinf/analysis/tables.py",
        "(b, s) not in comp.runs or (np.isnan(x) and np.isnan(y))",
        "(b, s) not in comp.runs or (np.isnan(x) or np.isnan(y))",
        ["tests/analysis/test_report.py::test_worst_cases_and_win_rates_count_divergence_as_failure_and_loss"],
    ),
]


def _copy_tree(dest: Path) -> None:
    ignore = shutil.ignore_patterns(".venv", ".git", "results", "__pycache__", ".pytest_cache", "*.mcap", "*.rrd")
    for name in ("nlhinf", "mjcf", "benchmarks", "tests"):
        shutil.copytree(ROOT / name, dest / name, ignore=ignore)
    shutil.copy(ROOT / "pyproject.toml", dest / "pyproject.toml")


def run(number: int) -> tuple[bool, float, str]:
    what, rel, old, new, tests = MUTATIONS[number - 1]
    missing = [t for t in tests if not (ROOT / t.split("::", 1)[0]).is_file()]
    if missing:  # pytest's "file not found" exits non-zero: it would read as caught
        return False, 0.0, f"no test file {missing[0].split('::', 1)[0]}: the mutation list is stale"
    with tempfile.TemporaryDirectory(prefix="nlhinf-mutant-") as tmp:
        root = Path(tmp)
        _copy_tree(root)
        path = root / rel
        text = path.read_text()
        if text.count(old) != 1:
            return False, 0.0, f"the text to mutate is not found once in {rel}: the mutation list is stale"
        path.write_text(text.replace(old, new))
        env = {**os.environ, "PYTHONPATH": str(root)}  # the copy's package ahead of the installed one
        t0 = time.monotonic()
        proc = subprocess.run(
            [sys.executable, "-m", "pytest", "-x", "-q", "-m", "not slow", "-p", "no:cacheprovider", *tests],
            cwd=root,
            env=env,
            capture_output=True,
            text=True,
        )
        # only failing tests catch a mutant: pytest's usage error (4) or "no tests ran" (5), e.g. a stale node id,
        # would read as a catch
        caught = proc.returncode in (1, 2)
        last = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else proc.stderr.strip()[-200:]
        return caught, time.monotonic() - t0, last


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="benchmarks/tools/mutation.py",
        description="Apply each mutation to a copy of the tree; a test must catch it.",
    )
    parser.add_argument("numbers", nargs="*", type=int, help=f"mutations to apply, 1 to {len(MUTATIONS)} (all)")
    args = parser.parse_args(argv)
    bad = [i for i in args.numbers if not 1 <= i <= len(MUTATIONS)]
    if bad:
        parser.error(f"no mutation {bad[0]}: they are numbered 1 to {len(MUTATIONS)}")
    numbers = args.numbers or range(1, len(MUTATIONS) + 1)
    survived = 0
    for i in numbers:
        caught, seconds, last = run(i)
        survived += not caught
        verdict = "caught" if caught else "SURVIVED"
        print(f"{i:2d} {verdict:8s} {seconds:6.1f} s  {MUTATIONS[i - 1][0]}  [{last}]", flush=True)
    print(f"{len(numbers) - survived} of {len(numbers)} mutations caught")
    return 1 if survived else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
