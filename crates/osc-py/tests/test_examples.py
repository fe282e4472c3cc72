"""The plotted examples of examples/python: each runs into a temporary directory, writes its
PNG and returns/prints a metric that must lie within the bound the notes' theory implies."""

import importlib
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("matplotlib")

EXAMPLES = Path(__file__).resolve().parents[3] / "examples" / "python"


def run_example(name, out_dir, capsys):
    sys.path.insert(0, str(EXAMPLES))
    try:
        module = importlib.import_module(name)
        metrics = module.main([str(out_dir)])
    finally:
        sys.path.remove(str(EXAMPLES))
    printed = capsys.readouterr().out
    png = Path(out_dir) / f"{name}.png"
    assert png.is_file() and png.stat().st_size > 10_000, png
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert printed.startswith(name + ":"), printed
    return metrics


def test_null_space_3r(tmp_path, capsys):
    # §5.1.4: with J̄ the null-space torque produces no end-effector acceleration (drift at
    # the integration-error level), with J⁺ it does (drift of millimetres).
    m = run_example("null_space_3r", tmp_path, capsys)
    assert m["dynamically_consistent_drift"] < 1e-6
    assert m["pseudo_inverse_drift"] > 1e-3
    assert m["pseudo_inverse_drift"] >= 100 * m["dynamically_consistent_drift"]
    assert m["null_space_amplitude"] > 0.1  # the null-space motion did happen


def test_puma_goal_position(tmp_path, capsys):
    # §4.3.3: straight line, speed capped at V_max and reached during the cruise.
    m = run_example("puma_goal_position", tmp_path, capsys)
    assert m["max_line_deviation"] < 1e-3
    assert m["peak_speed"] <= 1.02 * m["v_max"]
    assert m["peak_speed"] >= 0.95 * m["v_max"]
    assert m["final_error"] < 1e-3


def test_trajectory_tracking(tmp_path, capsys):
    # §4.3.4: with exact decoupling and feed-forward, the errors stay at the level of the
    # start transient and the zero-order hold.
    m = run_example("trajectory_tracking", tmp_path, capsys)
    assert m["rms_position"] < 1e-4
    assert m["rms_orientation"] < 1e-3


def test_force_control_plane(tmp_path, capsys):
    # §4.4.4: settled normal force within 1% of f_d, tangential error below 1 mm.
    m = run_example("force_control_plane", tmp_path, capsys)
    assert m["rms_force_error"] < 0.01 * m["desired_force"]
    assert m["max_force_error"] < 0.05 * m["desired_force"]
    assert m["rms_tangential_error"] < 1e-3


def test_puma_singularities(tmp_path, capsys):
    # §5.2.3: Fig. 5.4 (the three locks and their types), Fig. 5.5 (Type 1: along the arm's
    # line without wrist roll) and Fig. 5.6 (Type 2: 45° about n by q4/q6 self-motion and q5).
    m = run_example("puma_singularities", tmp_path, capsys)
    for name in ["puma_singularities_fig_5_5", "puma_singularities_fig_5_6"]:
        png = tmp_path / f"{name}.png"
        assert png.is_file() and png.stat().st_size > 10_000, png
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert m["kinds"] == {"elbow": "type1", "wrist": "type2", "head": "type2"}
    assert m["fig_5_5_final_error"] < 1e-4 and m["fig_5_5_wrist_roll_motion"] < 1e-3
    dq = m["fig_5_6_joint_change_deg"]
    assert m["fig_5_6_final_orientation_error"] < 1e-3
    assert abs(abs(dq[4]) - 45.0) < 1.0 and abs(dq[3] + dq[5]) < 2.0 and abs(dq[3]) > 10.0
    assert m["peak_torque_ratio"] <= 1.0


def test_macro_mini_coordination(tmp_path, capsys):
    # §7.3: the gantry alone is slow; whole-system control is as fast as the mini, and only with
    # the mid-range potential (eq. 7.19-7.21) does the mini come back into its working range.
    m = run_example("macro_mini_coordination", tmp_path, capsys)
    macro, whole, dextrous = m["macro_alone"], m["whole_system"], m["dextrous"]
    assert macro["rise_time"] > 1.5 * dextrous["rise_time"]
    assert abs(whole["rise_time"] - dextrous["rise_time"]) < 0.2 * dextrous["rise_time"]
    assert whole["final_mini_excursion"] > 1.0 > 0.2 > dextrous["final_mini_excursion"]
    assert macro["circle_peak_error"] > 3.0 * dextrous["circle_peak_error"]


def test_example_command_line(tmp_path):
    # The command-line entry point (as a user runs it): PNG in the given directory.
    done = subprocess.run(
        [sys.executable, str(EXAMPLES / "puma_goal_position.py"), str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    assert "peak speed" in done.stdout
    assert (tmp_path / "puma_goal_position.png").is_file()


def test_inertial_ellipsoids(tmp_path, capsys):
    # Chapter 6: Fig. 6.2/6.4 (ellipsoid beside belted ellipsoid) and Fig. 6.5 (the Panda's
    # self-motion at a fixed flange pose changes the effective mass).
    m = run_example("inertial_ellipsoids", tmp_path, capsys)
    png = tmp_path / "inertial_ellipsoids_fig_6_5.png"
    assert png.is_file() and png.stat().st_size > 10_000, png
    assert m["max_pose_error"] < 1e-6
    assert m["self_motion_states"] > 20 and m["self_motion_arc"] > 0.5
    lo, hi = m["m_x_range"]
    assert 0 < lo < hi and hi > 1.1 * lo  # the self-motion changes m_u along x0
    for a, b in m["poses"].values():
        assert 0 < a < b


def test_macro_mini_3dof(tmp_path, capsys):
    # §7.2, Fig. 7.3: the macro/mini's effective mass never exceeds the mini's (Theorem 2),
    # Λ0 and Λ_m match the closed forms (the notes' misprint of Λ0(1) corrected), and the
    # macro does reduce it in some direction.
    m = run_example("macro_mini_3dof", tmp_path, capsys)
    assert m["max_mass_ratio"] <= 1.0 + 1e-12
    assert m["closed_form_error"] < 1e-12
    assert m["min_mass_ratio"] < 0.9


def test_multi_arm_scenarios(tmp_path, capsys):
    # Ch. 8 (a)–(c) on osc-sim's RigSimulator, the bounds of osc-scenarios' tests: circle error
    # 3e-6 m, tension 3e-9 N, path change by the tension step 8e-7 m (torques held 1 ms);
    # plate 7e-7 m, internal forces 1e-9 N; Pandas' posture swing 0.3 rad moves the box by
    # 1.5e-12 m with the law at every RK4 stage.
    m = run_example("multi_arm_scenarios", tmp_path, capsys)
    for name in ("box_circle", "plate_line", "pandas_posture"):
        assert (tmp_path / f"multi_arm_{name}.csv").is_file()
    assert m["box_circle_error"] < 5e-3 and m["box_tension_error"] < 0.1
    assert m["box_path_change"] < 5e-6
    assert m["plate_position_error"] < 1e-3 and m["plate_internal_force_error"] < 1e-3
    assert m["pandas_joint_swing"] > 0.1 and m["pandas_path_change"] < 1e-10
    assert m["closure_error"] < 1e-9


def test_multi_arm_box(tmp_path, capsys):
    # Ch. 8 (eq. 8.13 with the virtual linkage) on rapier: two PUMAs carry a 2 kg box once
    # around a 5 cm circle in 1 s holding 10 N of tension. Measured: max path error 9e-5 m,
    # tension within 0.11 N of the command after the first 50 ms (rapier's soft joints and the
    # zero-order hold), internal moments ≈ 1e-2 N·m, loop closure ≈ 1e-7 m.
    m = run_example("multi_arm_box", tmp_path, capsys)
    assert (tmp_path / "multi_arm_box.csv").is_file()
    assert m["max_position_error"] < 1e-3 and m["final_position_error"] < 1e-3
    assert m["max_orientation_error"] < 1e-3
    assert abs(m["mean_tension"] - m["commanded_tension"]) < 0.05
    assert m["max_tension_error"] < 0.5
    assert m["max_internal_moment"] < 0.1
    assert m["max_loop_closure_error"] < 1e-5
