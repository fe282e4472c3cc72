"""The scenarios of the CS327A notes, simulated in Rust (osc-sim) with the GIL released.

Each function returns a dict with the scenario's metrics (floats, or dicts of floats), the
one-line ``summary``, the ``csv`` text of the recorded runs, and ``runs``: a dict from the run
label to its series (numpy arrays ``t`` (N,), ``q``, ``qd``, ``tau`` (N, n), ``x`` (N, 3),
``contact_force`` (N, 3) when recorded, and the task-error columns such as ``ex``).

Every function accepts the keyword overrides ``duration`` (s), ``dt`` (plant step, s),
``integrator`` ("rk4", "semi_implicit_euler" or "symplectic_euler") and ``model`` (an
:class:`osc.Model` in place of the scenario's robot, which by default is the model bundled with
osc, so that no file is read).

========================  =============================  ====================================
function                  notes                          metrics
========================  =============================  ====================================
dynamic_consistency       §5.1.4, Fig. 5.1 / 5.2         pseudo_inverse_drift,
                                                         dynamically_consistent_drift
goal_position             §4.3.3, eq. 4.29-4.33          max_line_deviation, peak_speed, v_max
trajectory_tracking       §4.3.4, §4.4.5                 single_rate / two_rate RMS errors
force_control             §4.4.4                         rms_force_error, rms_tangential_error
passive_vs_decoupling     §4.3.1 vs §4.3.2               settling times, path deviations
robustness                §4.3.2, eq. 4.22-4.26          tracking errors with perturbed models
fig_5_5                   §5.2.3, Fig. 5.5 (elbow lock)  held_position_error, final_error,
                                                         wrist_roll_motion
fig_5_6                   §5.2.3, Fig. 5.6 (wrist lock)  final_orientation_error,
                                                         joint_change, arm_joint_motion
macro_mini_coordination   §7.3, eq. 7.19-7.21            per strategy: rise_time,
                                                         circle_peak_error, mini_excursion
multi_arm_box_circle      ch. 8 (a), eq. 8.13, G⁻¹       circle_error, tension_error,
                                                         path_change
multi_arm_plate_line      ch. 8 (b), virtual linkage     position_error, orientation_error,
                                                         internal_force_error
multi_arm_pandas_posture  ch. 8 (c), Theorem 4, eq. 8.21 joint_swing, path_change
========================  =============================  ====================================

The singularity scenarios (``fig_5_5``, ``fig_5_6``) run :class:`osc.SingularityAwareController`
on the PUMA 560 (§5.2, eq. 5.15-5.18); their runs also hold ``position_error`` and
``orientation_error`` (N, 3) and the controller's ``singular_count``, ``full_task_weight`` and
``min_ratio`` per sample, and they accept ``closed_form`` (the PUMA closed form, default, or the
numeric detector) and ``distance`` (m) / ``angle`` (rad).

``macro_mini_coordination`` runs the PUMA 560 on a 2-axis gantry (``osc.models.puma560_gantry``)
with three strategies (the gantry alone, whole-system control without and with the mid-range
potential of :class:`osc.DextrousCoordination`); its ``strategies`` entry maps each strategy's
name to its metrics.

The chapter 8 scenarios (``multi_arm_*``) run :class:`osc.MultiArmTracking` on osc-sim's
closed-chain ``RigSimulator`` (RK4 with projection onto the loop closures) for the bundled
rigs; they take ``dt`` (the servo period = simulator step) and, for (a) and (c),
``per_stage`` (the control law at every RK4 stage), not the single-arm overrides. Their runs
hold ``t``, ``position`` and ``reference`` (N, 3), ``orientation_error`` (N,),
``internal_commanded`` and ``internal_measured`` (N, 6N − 6: tensions, then internal
moments, measured from the simulator's grasp wrenches), ``q`` (N, n) and
``max_closure_error``; ``csv`` has a leading ``run`` column.
"""

from . import _native

dynamic_consistency = _native.scenario_dynamic_consistency
goal_position = _native.scenario_goal_position
trajectory_tracking = _native.scenario_trajectory_tracking
force_control = _native.scenario_force_control
passive_vs_decoupling = _native.scenario_passive_vs_decoupling
robustness = _native.scenario_robustness
fig_5_5 = _native.scenario_fig_5_5
fig_5_6 = _native.scenario_fig_5_6
macro_mini_coordination = _native.scenario_macro_mini_coordination
multi_arm_box_circle = _native.scenario_multi_arm_box_circle
multi_arm_plate_line = _native.scenario_multi_arm_plate_line
multi_arm_pandas_posture = _native.scenario_multi_arm_pandas_posture

__all__ = [
    "dynamic_consistency",
    "goal_position",
    "trajectory_tracking",
    "force_control",
    "passive_vs_decoupling",
    "robustness",
    "fig_5_5",
    "fig_5_6",
    "macro_mini_coordination",
    "multi_arm_box_circle",
    "multi_arm_plate_line",
    "multi_arm_pandas_posture",
]
