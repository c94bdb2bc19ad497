"""Our SmcBpController.fmu and ReferenceTrajectory.fmu fly a FOREIGN plant: an independent,
pure-Python implementation of the quadrotor equations (docs/equations.md section 1), packaged
as an FMI 2.0 CS FMU with pythonfmu at test time (tests/python/foreign_plant/PyQuadrotorPlant.py).

The closed loop is examples/closed_loop_fmpy.py's `run` (fmpy's FMU2Slave, the sampling order of
docs/equations.md section 6), once with our Rust QuadrotorPlant.fmu and once with the foreign plant,
same method 3 (improved BP), same h = 1 ms, the full 60 s paper scenario. What this proves:

  * the interface contract (variable names, causalities, SI units, parameter names, sampling
    order, "outputs at t_k are the state X_k") is the one the equations describe, and not an
    accident of the Rust plant and the Rust controller agreeing with each other;
  * the controller tracks on a plant it has never been built with.

Both plants are RK4 of the same right-hand side with the inputs held, so the two closed loops
may differ by floating-point rounding only. Measured: bit-identical (max difference 0); a
mathematically identical reordering of the RK4 sum in the foreign plant gives ~1e-16 m, i.e. the
loop does not amplify rounding. SAMPLE_TOL = 1e-9 leaves seven orders of magnitude for another
libm or compiler, while any contract error is far above it: a relative error of 1e-8 in g alone
moves z by 2.5e-6 m (test_comparison_detects_a_tiny_plant_difference checks that sensitivity).

Runtime: the five 60 s flights run as parallel subprocesses (see foreign_plant/fly_closed_loop.py
for why a subprocess: pythonfmu's binary crashes at process exit); about 20 s in total on two
cores (one 60 s flight: ~4 s with either plant).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from conftest import FMU_DIR, PLANT_FMU, require_fmu

HERE = Path(__file__).resolve().parent
PLANT_SOURCE = HERE / "foreign_plant" / "PyQuadrotorPlant.py"
FLY = HERE / "foreign_plant" / "fly_closed_loop.py"

METHOD = 3  # improved BP, the proposed method
H = 1e-3
STOP = 60.0
RMS_TOL = 1e-3  # m: RMS tracking error per axis, foreign vs Rust plant (the requirement)
WAYPOINT_TOL = 1e-3  # m: where the vehicle must be while the reference holds a waypoint
SAMPLE_TOL = 1e-9  # m, rad, m/s, rad/s: sample-by-sample state difference (see module doc)
INPUT_TOL = 1e-6  # N: U1..U4 difference (U1 ~ 11 N; measured ~1e-15 with reordered rounding)

POS = ["x", "y", "z"]
REF = ["x_d", "y_d", "z_d"]
STATES = ["x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot",
          "phi_dot", "theta_dot", "psi_dot"]
U = ["U1", "U2", "U3", "U4"]

# Plant parameters per case (the controller keeps its nominal Table 1 values).
CASES = {
    "nominal": {"m": 1.1},
    # the paper scenario's heavy plant (docs/equations.md section 6: m, Ix, Iy x 1.2, Iz x 0.8; the
    # controller keeps Table 1), and max_step = 0.3 ms: ceil(1/0.3) = 4 RK4 sub-steps of 0.25 ms per
    # communication step. Exercises the parameter plumbing and the sub-step rule on both plants. The
    # mismatch costs z tracking (a ~2 cm steady droop), so this case is compared between plants
    # only.
    "heavy_substeps": {"m": 1.1 * 1.2, "Ix": 1.22 * 1.2, "Iy": 1.22 * 1.2, "Iz": 2.2 * 0.8,
                       "max_step": 3e-4},
}
TRACKING_CASES = ["nominal"]  # cases where the absolute tracking checks apply
# Sensitivity control: the foreign plant with g off by one part in a million.
PERTURBED = {"m": 1.1, "g": 9.8 * (1 + 1e-6)}

# (t_from, t_to, x, y, z): the reference holds these waypoints (docs/equations.md section 2),
# so both closed loops must actually have flown there.
HOLDS = [
    (10.0, 10.0, 0.3, 0.6, 0.6),
    (20.0, 30.0, 0.3, 0.3, 0.6),
    (40.0, 40.0, 0.6, 0.3, 0.6),
    (50.0, 60.0, 0.6, 0.6, 0.6),
]


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONDONTWRITEBYTECODE"] = "1"  # no __pycache__ next to the sources
    return env


@pytest.fixture(scope="session")
def foreign_plant_fmu(tmp_path_factory) -> Path:
    """PyQuadrotorPlant.fmu, built from the pure-Python plant with `python -m pythonfmu build`
    (offline: pythonfmu ships the FMU binary). Built from a copy so that the build leaves
    nothing in the source tree."""
    work = tmp_path_factory.mktemp("foreign_plant")
    src = work / "src"
    src.mkdir()
    shutil.copy2(PLANT_SOURCE, src / PLANT_SOURCE.name)
    out = work / "fmu"
    proc = subprocess.run(
        [sys.executable, "-m", "pythonfmu", "build", "-f", str(src / PLANT_SOURCE.name), "-d", str(out)],
        capture_output=True, text=True, env=_env(), timeout=300,
    )
    fmu = out / "PyQuadrotorPlant.fmu"
    if proc.returncode != 0 or not fmu.is_file():
        pytest.fail(f"pythonfmu build failed (rc {proc.returncode}):\n{proc.stdout}\n{proc.stderr}",
                    pytrace=False)
    return fmu


@pytest.fixture(scope="session")
def flights(foreign_plant_fmu, tmp_path_factory) -> dict[tuple[str, str], dict]:
    """Every closed-loop flight, keyed by (plant, case): plant 'rust' or 'foreign', case a key
    of CASES or 'perturbed'. Each value: {'t': times, name: column, ..., 'plant_tool': ...}."""
    for name in ("SmcBpController.fmu", "ReferenceTrajectory.fmu"):
        require_fmu(FMU_DIR / name)
    require_fmu(PLANT_FMU)
    out_dir = tmp_path_factory.mktemp("flights")
    jobs = [(plant, case, params) for case, params in CASES.items() for plant in ("rust", "foreign")]
    jobs.append(("foreign", "perturbed", PERTURBED))
    procs = {}
    for plant, case, params in jobs:
        out = out_dir / f"{plant}-{case}.npz"
        cmd = [sys.executable, str(FLY), str(out), "--fmu-dir", str(FMU_DIR), "--method", str(METHOD),
               "--step", repr(H), "--stop", repr(STOP)]
        cmd += [f"--param={k}={v!r}" for k, v in params.items()]
        if plant == "foreign":
            cmd += ["--plant-fmu", str(foreign_plant_fmu)]
        procs[(plant, case)] = (out, subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                                      text=True, env=_env()))
    results, failures = {}, []
    for key, (out, proc) in procs.items():
        try:
            stdout, stderr = proc.communicate(timeout=900)
        except subprocess.TimeoutExpired:
            proc.kill()
            stdout, stderr = proc.communicate()
        if proc.returncode != 0 or not out.is_file():
            failures.append(f"{key}: rc {proc.returncode}\n{stdout}\n{stderr}")
            continue
        with np.load(out) as npz:
            columns = [str(c) for c in npz["columns"]]
            data = npz["data"]
            results[key] = {c: data[:, i] for i, c in enumerate(columns)}
            results[key]["t"] = results[key]["time"]
            results[key]["plant_tool"] = str(npz["plant_generation_tool"])
    if failures:
        pytest.fail("closed-loop flight failed:\n" + "\n".join(failures), pytrace=False)
    return results


def rms_errors(run) -> np.ndarray:
    return np.array([np.sqrt(np.mean((run[r] - run[p]) ** 2)) for p, r in zip(POS, REF)])


def test_foreign_plant_has_our_plant_interface(foreign_plant_fmu):
    """Same variables (name, causality, variability) as QuadrotorPlant.fmu without its options
    (the paper plant: value references 0-24, docs/plant-options.md §12), parameter defaults
    equal; and it really is the pythonfmu build, not a copy of ours."""
    ours = read_model_description(str(require_fmu(PLANT_FMU)))
    theirs = read_model_description(str(foreign_plant_fmu), validate=False)
    assert theirs.generationTool.startswith("PythonFMU"), theirs.generationTool
    assert theirs.coSimulation.modelIdentifier == "PyQuadrotorPlant"

    paper = [v for v in ours.modelVariables if v.valueReference <= 24]
    assert len(paper) == 25 and len(ours.modelVariables) > 25

    def interface(variables):
        return {v.name: (v.causality, v.variability, v.type) for v in variables}

    assert interface(theirs.modelVariables) == interface(paper)
    ours_start = {v.name: float(v.start) for v in paper if v.start is not None}
    theirs_start = {v.name: float(v.start) for v in theirs.modelVariables if v.start is not None}
    for name, value in ours_start.items():
        assert theirs_start.get(name) == value, name


@pytest.mark.parametrize("case", list(CASES))
def test_closed_loop_tracks_on_foreign_plant(flights, case):
    rust, foreign = flights[("rust", case)], flights[("foreign", case)]
    assert rust["plant_tool"] == "quadrotor-fmu"
    assert foreign["plant_tool"].startswith("PythonFMU")
    n = int(round(STOP / H)) + 1
    for run in (rust, foreign):
        assert len(run["t"]) == n and run["t"][-1] == pytest.approx(STOP)

    rms_rust, rms_foreign = rms_errors(rust), rms_errors(foreign)
    print(f"\n[{case}] RMS position error x, y, z [m]: rust {rms_rust}, foreign {rms_foreign}")
    np.testing.assert_array_less(np.abs(rms_foreign - rms_rust), RMS_TOL)
    if case not in TRACKING_CASES:
        return
    # Both actually track (the loop is not trivially equal because nothing moves) ...
    np.testing.assert_array_less(rms_rust, RMS_TOL)
    np.testing.assert_array_less(rms_foreign, RMS_TOL)
    # ... and both fly the whole route: at every held waypoint within 1 mm.
    for t0, t1, *target in HOLDS:
        window = (rust["t"] >= t0 - H / 2) & (rust["t"] <= t1 + H / 2)
        assert window.any()
        for run in (rust, foreign):
            for axis, want in zip(POS, target):
                worst = np.max(np.abs(run[axis][window] - want))
                assert worst < WAYPOINT_TOL, f"{axis} off {want} by {worst} m at t in [{t0}, {t1}] s"
            assert np.max(np.abs(run["psi"][window] - 0.5)) < WAYPOINT_TOL


@pytest.mark.parametrize("case", list(CASES))
def test_trajectories_agree_sample_by_sample(flights, case):
    rust, foreign = flights[("rust", case)], flights[("foreign", case)]
    np.testing.assert_array_equal(foreign["t"], rust["t"])
    diffs = {name: float(np.max(np.abs(foreign[name] - rust[name]))) for name in STATES + U}
    print(f"\n[{case}] max |foreign - rust| per variable: {diffs}")
    for name in STATES:
        assert diffs[name] <= SAMPLE_TOL, f"{name}: max difference {diffs[name]:.3g}"
    for name in U:
        assert diffs[name] <= INPUT_TOL, f"{name}: max difference {diffs[name]:.3g} N"


def test_comparison_detects_a_tiny_plant_difference(flights):
    """The sample-by-sample check is not vacuous: the same foreign plant with g changed by one
    part in a million (a parameter the foreign FMU must honour) is caught by a wide margin, and
    still tracks, so RMS alone could never have told the two apart."""
    rust, perturbed = flights[("rust", "nominal")], flights[("foreign", "perturbed")]
    dz = float(np.max(np.abs(perturbed["z"] - rust["z"])))
    print(f"\ng * (1 + 1e-6): max |dz| = {dz:.3g} m")
    assert dz > 1000 * SAMPLE_TOL
    np.testing.assert_array_less(np.abs(rms_errors(perturbed) - rms_errors(rust)), RMS_TOL)
