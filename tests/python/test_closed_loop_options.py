"""QuadrotorClosedLoop.fmu with the plant options of issue 14 (docs/plant-options.md section 12),
in fmpy:
- fmpy's validate_fmu accepts the modelDescription with the new variables;
- with the default parameters `simulate_fmu` gives today's paper loop: bit for bit the Rust
  three-FMU co-simulation (`quadrotor-fmu paper`, h = 1 ms) at the output points, and the new
  running metrics are the running max/min over that recording (no rotors, no saturation);
- a preset with rigid-body dynamics and rotor actuation (vehicle = 3 crazyflie2, dynamics = 2,
  actuation = 2) simulates and tracks the path, with its rotors near the Crazyflie's hover speed;
- the host wind inputs act through the drag.
"""

from __future__ import annotations

import csv
import subprocess

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import FMU_DIR, REPO_ROOT, require_fmu

CLI = REPO_ROOT / "target" / "release" / "quadrotor-fmu"
CLOSED_LOOP_FMU = FMU_DIR / "QuadrotorClosedLoop.fmu"
PERIOD = 1e-3
EVERY = 10  # output interval / control period
DURATION = 10.0
COLUMNS = ["x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot",
           "psi_dot", "x_d", "y_d", "z_d", "psi_d", "U1", "U2", "U3", "U4", "s_z", "s_phi",
           "s_theta", "s_psi", "c_z", "eps_z", "c_psi", "eps_psi", "alpha_z", "alpha_psi",
           "phi_d", "theta_d"]
NEW_OUTPUTS = ["p", "q", "r", "q0", "q1", "q2", "q3", "rotor1_speed", "rotor2_speed", "rotor3_speed",
               "rotor4_speed", "w1", "w2", "w3", "w4", "rotors_saturated", "sat_fraction", "max_abs_ex",
               "max_abs_ey", "max_abs_ez", "min_z"]


@pytest.fixture(scope="module")
def closed_loop_fmu():
    return require_fmu(CLOSED_LOOP_FMU)


@pytest.fixture(scope="module")
def rust_three_fmus(tmp_path_factory) -> dict[str, np.ndarray]:
    """`quadrotor-fmu paper --plants nominal --methods improved_bp --duration 10`: h = 1 ms."""
    if not CLI.is_file():
        pytest.fail(f"{CLI} not found: run `cargo build --release` first", pytrace=False)
    out = tmp_path_factory.mktemp("paper")
    subprocess.run([str(CLI), "paper", "--plants", "nominal", "--methods", "improved_bp", "--duration",
                    str(DURATION), "--out", str(out), "--fmu-dir", str(FMU_DIR)],
                   check=True, capture_output=True, cwd=REPO_ROOT)
    with open(out / "nominal_improved_bp.csv") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert data.shape[0] == 10_001
    return {name: data[:, i] for i, name in enumerate(header)}


def test_validate_fmu_and_the_new_variables(closed_loop_fmu):
    assert validate_fmu(str(closed_loop_fmu)) == []
    md = read_model_description(str(closed_loop_fmu))
    by_name = {v.name: v for v in md.modelVariables}
    assert set(NEW_OUTPUTS) <= {n for n, v in by_name.items() if v.causality == "output"}
    assert [v.name for v in md.modelVariables if v.causality == "input"] == ["wind_x", "wind_y", "wind_z"]
    for name, start in [("dynamics", "1"), ("actuation", "1"), ("vehicle", "1"), ("turb_form", "1"),
                        ("sensor_delay", "0"), ("ground", "false"), ("tau_motor", "0"), ("w_max", "10000")]:
        assert str(by_name[name].start).lower() == start, name
    assert by_name["vehicle"].type == "Enumeration"
    # The preset rule is stated where a user reads it.
    assert "ctrl_m" in by_name["vehicle"].description and "without model error" in by_name["vehicle"].description


def test_the_default_simulation_is_todays_paper_loop(closed_loop_fmu, rust_three_fmus):
    res = simulate_fmu(str(closed_loop_fmu), stop_time=DURATION, output_interval=PERIOD * EVERY)
    ref = rust_three_fmus
    k = np.arange(len(res)) * EVERY
    assert len(res) == 1001
    for name in COLUMNS:
        got, want = np.asarray(res[name], dtype=float), ref[name][k]
        bad = np.flatnonzero(got.view(np.uint64) != want.view(np.uint64))
        assert bad.size == 0, f"{name}: {bad.size} points differ, first at {bad[0]}: {got[bad[0]]!r} vs {want[bad[0]]!r}"
    # The new metrics over the internal samples 0..K, from the 1 ms recording in the same order.
    for a in "xyz":
        running = np.maximum.accumulate(np.abs(ref[f"{a}_d"] - ref[a]))
        np.testing.assert_array_equal(res[f"max_abs_e{a}"], running[k])
    np.testing.assert_array_equal(res["min_z"], np.minimum.accumulate(ref["z"])[k])
    for name in ["rotor1_speed", "w4", "rotors_saturated", "sat_fraction"]:
        assert not np.any(res[name]), name
    quat = np.stack([res[f"q{i}"] for i in range(4)])
    np.testing.assert_allclose((quat ** 2).sum(axis=0), 1.0, atol=1e-15)


def test_a_crazyflie_with_rigid_body_and_rotors_simulates(closed_loop_fmu):
    res = simulate_fmu(str(closed_loop_fmu), stop_time=15.0, output_interval=0.01,
                       start_values={"vehicle": 3, "dynamics": 2, "actuation": 2})
    assert len(res) == 1501
    for name in ["x", "y", "z", "U1", "rotor1_speed", "w1"]:
        assert np.all(np.isfinite(res[name])), name
    # No parameter error (the preset sets the controller's nominal model): the path is tracked.
    # The height lags behind the climb (measured up to 0.13 m: the preset's drag and motor lag are
    # not in the controller's model, and the height channel is slow); x, y within 34 mm (measured).
    for a, bound in [("x", 0.05), ("y", 0.05), ("z", 0.2)]:
        e = np.abs(res[f"{a}_d"] - res[a])
        assert e.max() < bound, f"{a}: largest error {e.max()} m"
        assert res[f"max_abs_e{a}"][-1] >= e.max()
    # The rotors turn near the Crazyflie's hover speed (1733 rad/s; w_max 2500) and lag the
    # commands (tau_motor = 72 ms).
    speeds = np.stack([res[f"rotor{i}_speed"] for i in range(1, 5)])
    assert 1500 < speeds[:, -1].mean() < 2000, speeds[:, -1]
    assert np.any(res["rotor1_speed"] != res["w1"])
    assert 0.0 <= res["sat_fraction"][-1] < 0.01


def test_the_host_wind_acts_through_the_drag(closed_loop_fmu):
    wind = np.array([(0.0, 3.0, 0.0, 0.0), (5.0, 3.0, 0.0, 0.0)],
                    dtype=[("time", float), ("wind_x", float), ("wind_y", float), ("wind_z", float)])
    drag = {"drag_lin_x": 0.5, "drag_lin_y": 0.5, "drag_lin_z": 0.5}
    calm = simulate_fmu(str(closed_loop_fmu), stop_time=5.0, output_interval=0.01, start_values=drag)
    windy = simulate_fmu(str(closed_loop_fmu), stop_time=5.0, output_interval=0.01, start_values=drag,
                         input=wind)
    no_drag = simulate_fmu(str(closed_loop_fmu), stop_time=5.0, output_interval=0.01, input=wind)
    # Without drag the wind does nothing; with it, a 3 m/s wind along x pushes the vehicle.
    np.testing.assert_array_equal(no_drag["x"], simulate_fmu(str(closed_loop_fmu), stop_time=5.0,
                                                             output_interval=0.01)["x"])
    push = windy["x"] - calm["x"]
    assert push.max() > 1e-3, push.max()
    assert np.all(np.isfinite(windy["x"]))
