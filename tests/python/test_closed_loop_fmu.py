"""QuadrotorClosedLoop.fmu (trajectory -> controller -> plant inside one FMU) with fmpy's
`simulate_fmu`: the 60 s paper scenario with a 10 ms output interval (one doStep of ten 1 ms
control periods per output point) must equal the Rust three-FMU co-simulation
(`quadrotor-fmu paper`, fmi importer, h = 1 ms) at those points, bit for bit, and its running
metrics must equal the sums over the Rust recording done in the same order.

The wall time of `simulate_fmu` is printed (run with `-s` to see it); nothing is asserted about it.
"""

from __future__ import annotations

import csv
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import FMU_DIR, REPO_ROOT, require_fmu

CLI = REPO_ROOT / "target" / "release" / "quadrotor-fmu"
CLOSED_LOOP_FMU = FMU_DIR / "QuadrotorClosedLoop.fmu"
PERIOD = 1e-3
EVERY = 10  # output interval / control period
COLUMNS = ["x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot",
           "psi_dot", "x_d", "y_d", "z_d", "psi_d", "U1", "U2", "U3", "U4", "s_z", "s_phi",
           "s_theta", "s_psi", "c_z", "eps_z", "c_psi", "eps_psi", "alpha_z", "alpha_psi",
           "phi_d", "theta_d"]
METRICS = ["ise_x", "ise_y", "ise_z", "tv_U1", "tv_U2", "tv_U3", "tv_U4"]


@pytest.fixture(scope="module")
def closed_loop_fmu() -> Path:
    return require_fmu(CLOSED_LOOP_FMU)


@pytest.fixture(scope="module")
def rust_three_fmus(tmp_path_factory) -> dict[str, np.ndarray]:
    """`quadrotor-fmu paper --plants nominal --methods improved_bp`: the three FMUs, h = 1 ms."""
    if not CLI.is_file():
        pytest.fail(f"{CLI} not found: run `cargo build --release` first", pytrace=False)
    out = tmp_path_factory.mktemp("paper")
    subprocess.run([str(CLI), "paper", "--plants", "nominal", "--methods", "improved_bp", "--out", str(out),
                    "--fmu-dir", str(FMU_DIR)], check=True, capture_output=True, cwd=REPO_ROOT)
    with open(out / "nominal_improved_bp.csv") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert data.shape[0] == 60_001
    return {name: data[:, i] for i, name in enumerate(header)}


def running_metrics(r: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """The FMU's definitions, summed in its order: ise_a(K) = sum_{k<=K} (a_d - a)_k^2 * period,
    tv_Ui(K) = sum_{1<=k<=K} |Ui_k - Ui_(k-1)|."""
    out = {}
    for a in "xyz":
        e = (r[f"{a}_d"] - r[a]).tolist()
        acc, series = 0.0, []
        for v in e:
            acc += v * v * PERIOD
            series.append(acc)
        out[f"ise_{a}"] = np.array(series)
    for i in range(1, 5):
        u = r[f"U{i}"].tolist()
        acc, series = 0.0, [0.0]
        for k in range(1, len(u)):
            acc += abs(u[k] - u[k - 1])
            series.append(acc)
        out[f"tv_U{i}"] = np.array(series)
    return out


def test_validate_fmu(closed_loop_fmu):
    assert validate_fmu(str(closed_loop_fmu)) == []


def test_interface(closed_loop_fmu):
    md = read_model_description(str(closed_loop_fmu))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    paper_outputs = COLUMNS[:12] + ["x_d", "y_d", "z_d", "psi_d"] + COLUMNS[16:] + METRICS + ["n_samples"]
    # The paper loop's outputs first, in their order; the plant options' outputs after them
    # (tests/python/test_closed_loop_options.py).
    assert outputs[:len(paper_outputs)] == paper_outputs
    # The only inputs: the host wind of the plant options (0 by default, no effect without drag).
    assert [v.name for v in md.modelVariables if v.causality == "input"] == ["wind_x", "wind_y", "wind_z"]
    params = {v.name for v in md.modelVariables if v.causality == "parameter"}
    assert {"control_period", "method", "m", "l", "Ix", "Iy", "Iz", "g", "d", "max_step",
            "ctrl_m", "ctrl_l", "ctrl_Ix", "ctrl_Iy", "ctrl_Iz", "ctrl_g", "ctrl_d",
            "n_waypoints", "wp9_psi", "beta_z", "thrust_floor"} <= params
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit, v.name


def test_simulate_fmu_equals_the_rust_three_fmu_run(closed_loop_fmu, rust_three_fmus):
    simulate_fmu(str(closed_loop_fmu), stop_time=0.1, output_interval=0.01)  # load once (page cache)
    t0 = time.perf_counter()
    res = simulate_fmu(str(closed_loop_fmu), stop_time=60.0, output_interval=PERIOD * EVERY)
    wall = time.perf_counter() - t0
    print(f"\nfmpy simulate_fmu(QuadrotorClosedLoop, 60 s, output interval 10 ms): {wall * 1e3:.1f} ms wall")
    assert len(res) == 6001
    ref = rust_three_fmus
    metrics = running_metrics(ref)
    k = np.arange(len(res)) * EVERY
    np.testing.assert_array_equal(res["n_samples"], k + 1)
    for name in COLUMNS:
        got, want = np.asarray(res[name], dtype=float), ref[name][k]
        bad = np.flatnonzero(got.view(np.uint64) != want.view(np.uint64))
        assert bad.size == 0, (f"{name}: {bad.size} samples differ, first at t = {ref['time'][k[bad[0]]]}: "
                               f"FMU {got[bad[0]]!r} vs three FMUs {want[bad[0]]!r}")
    for name in METRICS:
        got, want = np.asarray(res[name], dtype=float), metrics[name][k]
        bad = np.flatnonzero(got.view(np.uint64) != want.view(np.uint64))
        assert bad.size == 0, f"{name}: {bad.size} samples differ, first at {bad[0]}: {got[bad[0]]!r} vs {want[bad[0]]!r}"
