"""A second Rust host: `fmi-sim` 0.7.0 from crates.io (jondo2010/rust-fmi, the repository of the
`fmi` importer crate the Rust master uses, but its own CLI master: "a pure Rust FMI simulator"
for one FMU, modelled on the reference fmusim). It runs
  * QuadrotorPlant.fmu alone: free fall and hover, against the closed forms (as
    test_interop_libcosim.py does with libcosim);
  * the whole closed loop, through the fmu-manipulation-toolbox container of
    test_hosts_fmucontainer.py (a single FMU, which is what fmi-sim can simulate): the container
    does the wiring (Jacobi, k*h clock), fmi-sim the stepping and the CSV; the result equals the
    fmpy Jacobi reference (measured 0.0, asserted <= 1e-9), hence differs from the Rust master
    exactly as the container and libcosim do (RMS path difference 46.6 um over 0..10 s).

scripts/setup.sh installs fmi-sim once into ~/.cache/quadrotor-fmu/fmi-sim-0.7.0 (`cargo install
--locked fmi-sim --version 0.7.0` compiles a few hundred crates, the arrow stack among them: about
14 min on two cores the first time), and scripts/test.sh points FMI_SIM at it and sets
QUADROTOR_REQUIRE_ALL_HOSTS=1, so in the suite these tests fail rather than skip when it is
missing. Run alone without it (e.g. plain pytest), they are skipped, saying so.

Quirks seen with 0.7.0 (not asserted, they are cosmetic): `fmi-sim -V` prints
"Error: fmi-sim 0.7.0" and exits 1 (clap's version display surfaces as an anyhow error);
"Recorded outputs at time ..." lines go to stdout even with -q.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

import hosts_common as hc

EPS = np.finfo(float).eps
INSTALL = "cargo install --locked fmi-sim --version 0.7.0 --root DIR"


def find_fmi_sim() -> str | None:
    candidates = [os.environ.get("FMI_SIM"), shutil.which("fmi-sim"),
                  str(Path.home() / ".cargo" / "bin" / "fmi-sim")]
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return c
    return None


@pytest.fixture(scope="module")
def fmi_sim() -> str:
    exe = find_fmi_sim()
    if exe is None and os.environ.get("QUADROTOR_REQUIRE_ALL_HOSTS") == "1":
        pytest.fail(f"fmi-sim not found (FMI_SIM={os.environ.get('FMI_SIM')}): scripts/setup.sh installs it", pytrace=False)
    if exe is None:
        pytest.skip(f"fmi-sim (crates.io fmi-sim 0.7.0) is not installed; scripts/setup.sh does not install "
                    f"it (a ~14 min build). To run these tests: `{INSTALL}` and set FMI_SIM=DIR/bin/fmi-sim")
    p = subprocess.run([exe, "-V"], capture_output=True, text=True, env={**os.environ, "RUST_BACKTRACE": "0"},
                       timeout=30)
    print(f"\nfmi-sim: {exe}: {(p.stdout + p.stderr).strip().splitlines()[:1]}")
    assert "fmi-sim" in p.stdout + p.stderr
    return exe


def run(exe: str, fmu: Path, out: Path, stop: float, *init: str) -> dict[str, np.ndarray]:
    cmd = [exe, "-q", "--model", str(fmu), "-o", str(out), "co-simulation", "--step", repr(hc.H),
           "-f", repr(stop), "-n", "0"]
    for v in init:
        cmd += ["--init-values", v]
    p = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "RUST_BACKTRACE": "0"}, timeout=300)
    assert p.returncode == 0 and out.is_file(), f"{' '.join(cmd)}: rc {p.returncode}\n{p.stderr[-2000:]}"
    r = hc.read_csv(out)
    n = int(round(stop / hc.H))
    assert len(r["time"]) == n + 1
    np.testing.assert_allclose(r["time"], np.arange(n + 1) * hc.H, rtol=0, atol=1e-12)
    return r


def test_fmi_sim_free_fall(fmi_sim, tmp_path, tmp_path_factory, plant_params):
    plant = hc.host_fmu_dir(tmp_path_factory) / "QuadrotorPlant.fmu"
    x = run(fmi_sim, plant, tmp_path / "free_fall.csv", 1.0)
    g, n = plant_params["g"], 1000
    t = x["time"]
    np.testing.assert_allclose(x["z"], -g * t * t / 2, rtol=0, atol=8 * n * EPS * g)
    np.testing.assert_allclose(x["z_dot"], -g * t, rtol=0, atol=8 * n * EPS * g)
    assert all(np.all(x[s] == 0.0) for s in hc.STATES if s not in ("z", "z_dot"))


def test_fmi_sim_hover(fmi_sim, tmp_path, tmp_path_factory, plant_params):
    plant = hc.host_fmu_dir(tmp_path_factory) / "QuadrotorPlant.fmu"
    mg = plant_params["m"] * plant_params["g"]
    x = run(fmi_sim, plant, tmp_path / "hover.csv", 1.0, f"U1={mg!r}")
    assert max(float(np.max(np.abs(x[s]))) for s in hc.STATES) <= 1e-12
    # The input arrived: a 1 % thrust deficit sinks it by g/200 = 4.9 cm in 1 s.
    y = run(fmi_sim, plant, tmp_path / "sink.csv", 1.0, f"U1={0.99 * mg!r}")
    assert y["z"][-1] == pytest.approx(-0.01 * plant_params["g"] / 2, rel=1e-9)


def test_fmi_sim_flies_the_closed_loop_container(fmi_sim, tmp_path, tmp_path_factory):
    stop = 10.0
    n = int(round(stop / hc.H))
    fmu, _ = hc.container_fmu(tmp_path_factory, "nominal")
    r = run(fmi_sim, fmu, tmp_path / "closed_loop.csv", stop)
    ref = hc.reference(tmp_path_factory, "jacobi", "nominal", n, grid="product")
    worst = hc.max_abs(r, ref, hc.STATES + hc.U)
    rust = {k: v[: n + 1] for k, v in hc.rust_master(tmp_path_factory, "nominal").items()}
    rms = hc.rms_position_difference(r, rust)
    print(f"\nfmi-sim + container vs fmpy Jacobi reference: max |diff| = {worst:.3g}; "
          f"vs Rust master 0..10 s: RMS path difference {rms:.4g} m, max {hc.max_abs(r, rust, hc.POS):.4g} m")
    assert worst <= 1e-9
    assert rms == pytest.approx(4.655e-5, rel=0.05)
