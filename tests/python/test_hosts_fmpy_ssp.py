"""fmpy 0.3.32's own SSP runner, fmpy.ssp.simulate_ssp, on ssp/QuadrotorClosedLoop.ssp.

It runs the closed loop, but it is a minimal master, and the tests pin down exactly how (each
assertion fails the day fmpy changes that behaviour):

  * it ignores the SSD's DefaultExperiment (stopTime 60, OSP step annotation): without
    arguments it runs 0..1 s with a step of stop/100 = 10 ms;
  * it ignores ParameterBindings: a package whose SystemStructure.ssd binds the heavy plant
    runs the nominal plant; the plant only gets the heavy values when they are passed as
    simulate_ssp(parameter_set=...), with names prefixed by the component ('plant.m', ...);
  * it reads only SystemStructure.ssd (read_ssd opens that name), so variants cannot be chosen;
  * transfer: Jacobi like libcosim (step every component with its connectors' values, then
    copy outputs to inputs), but every connector starts at 0.0 and nothing is exchanged before
    the first step, so the plant's first step [0, h] has U = 0: one millisecond of free fall,
    z(h) = -g h^2/2 = -4.9 um, z_dot(h) = -g h;
  * its clock is a running sum (time += step), and each result row is labelled with the time
    at the START of its step while holding the values after it (row k = the state at t_k+1).

With those rules, hosts_common.fmpy_loop('jacobi', zero_initial_inputs=True) on the running-sum
clock reproduces it to the last bit (measured max |diff| 0.0 over 60 s, asserted <= 1e-9).

Against the Rust master (rows re-aligned to t_k+1), nominal, 0..60 s: RMS path difference
5.89 mm, max 15.46 mm in z at t = 4.55 s, i.e. 300 times libcosim's. The one-sample delay is
still there (x, y: RMS 1.5 um), but the free-fall start dominates, and it is predictable: the
missing thrust over the first step is a velocity kick dz_dot = -g h = -9.8 mm/s. The z loop
keeps s_z = c_z e_z + e_z_dot on ds_z/dt = -(eps_z tanh s_z + beta_z s_z) (docs/equations.md
section 3), linearly e'' + (c + k) e' + c k e = 0 with c = c_z = 0.1/s, k = beta_z + eps_z =
0.4/s (Table 2 start values), whose response to the kick peaks at t* = ln(k/c)/(k - c) = 4.62 s
with |e| = g h (e^{-c t*} - e^{-k t*})/(k - c) = 15.43 mm: measured 15.46 mm at 4.55 s (asserted
within 2 %), then decays over tens of seconds (c_z = 0.1/s is a 10 s time constant).
Heavy plant (via parameter_set), 0..10 s: RMS 2.17 mm, max 6.39 mm: the same kick on a plant
the controller underestimates by 20 % (measured bands, +-5 %).

Runtime: ~9 s for the 60 s run (fmpy gets and sets one variable per call), ~3 s reference.
"""

from __future__ import annotations

import copy
import zipfile

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssv

import hosts_common as hc

STOP = 60.0
N = int(round(STOP / hc.H))
HEAVY_STOP = 10.0
REFERENCE_TOL = 1e-9
G = 9.8


def fmpy_ssp(ssp, stop, parameter_set=None, **kw) -> dict[str, np.ndarray]:
    r = simulate_ssp(str(ssp), stop_time=stop, step_size=hc.H, parameter_set=parameter_set, **kw)
    run = {name: np.asarray(r[name]) for name in r.dtype.names}
    for n in hc.STATES:
        run[n] = run[f"plant.{n}"]
    for n in hc.U:
        run[n] = run[f"controller.{n}"]
    for n in ("x_d", "y_d", "z_d", "psi_d"):
        run[n] = run[f"trajectory.{n}"]
    return run


def rows_expected(stop: float, h: float = hc.H) -> int:
    """simulate_ssp's loop: while time < stop: step; time += h."""
    t, rows = 0.0, 0
    while t < stop:
        rows += 1
        t += h
    return rows


def heavy_parameter_set(ssp):
    """resources/plant_heavy.ssv of the package, names prefixed for simulate_ssp."""
    ps = read_ssv(str(ssp), resource=hc.make_ssp.ssv_name("heavy"))
    ps = copy.deepcopy(ps)
    for p in ps.parameters:
        p.name = f"plant.{p.name}"
    return ps


def shifted(run: dict, n_rows: int) -> dict:
    """Samples 1..n_rows of a reference (the values a simulate_ssp row holds)."""
    return {k: v[1: n_rows + 1] for k, v in run.items()}


@pytest.fixture(scope="module")
def ssp(tmp_path_factory):
    return hc.ssp_file(tmp_path_factory)


@pytest.fixture(scope="module")
def nominal(ssp):
    return hc.once(("fmpy.ssp", "nominal", STOP), lambda: fmpy_ssp(ssp, STOP))


def test_fmpy_ssp_ignores_the_default_experiment(ssp):
    r = simulate_ssp(str(ssp))  # the SSD says 0..60 s, step 1 ms
    assert len(r) == 100
    np.testing.assert_allclose(np.diff(r["time"]), 0.01, rtol=0, atol=1e-12)
    assert r["time"][-1] == pytest.approx(0.99)


def test_fmpy_ssp_ignores_parameter_bindings(ssp, tmp_path_factory):
    heavy_default = hc.once("ssp-heavy-default", lambda: hc.make_ssp.make_ssp(
        hc.host_fmu_dir(tmp_path_factory), hc.work_dir(tmp_path_factory) / "ssp-heavy" / "QuadrotorClosedLoop.ssp",
        default_case="heavy"))
    with zipfile.ZipFile(heavy_default) as z:
        assert hc.make_ssp.ssv_name("heavy") in z.read("SystemStructure.ssd").decode()
    stop = 0.2
    bound = fmpy_ssp(heavy_default, stop)
    plain = fmpy_ssp(ssp, stop)
    explicit = fmpy_ssp(ssp, stop, parameter_set=heavy_parameter_set(ssp))
    # The binding changes nothing; the explicit parameter set changes the flight ...
    assert hc.max_abs(bound, plain, hc.STATES + hc.U) == 0.0
    assert hc.max_abs(explicit, plain, ["z"]) > 1e-3
    # ... into the heavy plant's (the Jacobi reference with the heavy parameters).
    n = rows_expected(stop)
    ref = hc.fmpy_loop(hc.host_fmu_dir(tmp_path_factory), "jacobi", n, hc.make_ssp.plant_params("heavy"),
                       times=hc.running_sum_times(n), zero_initial_inputs=True)
    assert hc.max_abs(explicit, shifted(ref, n), hc.STATES + hc.U) <= REFERENCE_TOL


def test_fmpy_ssp_starts_with_a_free_fall_step(nominal):
    h = hc.H
    assert nominal["time"][0] == 0.0  # labelled t = 0 ...
    assert nominal["z"][0] == pytest.approx(-G * h * h / 2, rel=1e-12)  # ... holding z(h) after U = 0
    assert nominal["z_dot"][0] == pytest.approx(-G * h, rel=1e-12)
    assert nominal["U1"][0] == pytest.approx(1.1 * G, rel=1e-6)  # what the plant gets next


def test_fmpy_ssp_is_the_zero_start_jacobi_loop(nominal, tmp_path_factory):
    n = rows_expected(STOP)
    # One step too many: after 60 000 additions of 0.001 the clock is still below 60, so a
    # 60 001st step runs, to t = 60.001 s, past the stop time.
    assert n == N + 1
    assert len(nominal["time"]) == n
    t_sum, _ = hc.running_sum_times(n)
    np.testing.assert_array_equal(nominal["time"], t_sum)
    assert 0 < STOP - nominal["time"][-1] < 1e-9
    ref = hc.reference(tmp_path_factory, "jacobi", "nominal", n, grid="running_sum", zero_initial_inputs=True)
    worst = hc.max_abs(nominal, shifted(ref, n), hc.STATES + hc.U)
    print(f"\nfmpy.ssp vs fmpy Jacobi reference (zero start, running-sum clock): max |diff| = {worst:.3g}")
    assert worst <= REFERENCE_TOL


def test_fmpy_ssp_vs_rust_master(nominal, ssp, tmp_path_factory):
    rust = hc.rust_master(tmp_path_factory, "nominal")
    n = len(rust["t"]) - 1  # rows 0..59 999 hold t_1..t_60000; the row past 60 s is left out
    later = {k: v[1:] for k, v in rust.items()}  # row k holds t_k+1
    nominal = {k: v[:n] for k, v in nominal.items()}
    rms = hc.rms_position_difference(nominal, later)
    dz = nominal["z"] - later["z"]
    k = int(np.argmax(np.abs(dz)))
    t_peak, peak = later["t"][k], abs(dz[k])
    horizontal = float(np.sqrt(np.mean((nominal["x"] - later["x"]) ** 2 + (nominal["y"] - later["y"]) ** 2)))
    want_peak, want_t = free_fall_kick_peak(hc.H)
    print(f"\nnominal: fmpy.ssp vs Rust master RMS path difference {rms:.4g} m; max |dz| {peak:.5g} m at "
          f"t = {t_peak:.3f} s (predicted {want_peak:.5g} m at {want_t:.2f} s); x-y RMS {horizontal:.3g} m")
    assert dz[k] < 0  # it fell first
    assert peak == pytest.approx(want_peak, rel=0.02)
    assert t_peak == pytest.approx(want_t, abs=0.3)
    assert rms == pytest.approx(5.893e-3, rel=0.05)
    assert horizontal < 1e-5

    heavy = hc.once(("fmpy.ssp", "heavy", HEAVY_STOP),
                    lambda: fmpy_ssp(ssp, HEAVY_STOP, parameter_set=heavy_parameter_set(ssp)))
    n = len(heavy["time"])
    assert n == rows_expected(HEAVY_STOP)
    ref = hc.reference(tmp_path_factory, "jacobi", "heavy", n, grid="running_sum", zero_initial_inputs=True)
    assert hc.max_abs(heavy, shifted(ref, n), hc.STATES + hc.U) <= REFERENCE_TOL
    rust = hc.rust_master(tmp_path_factory, "heavy")
    later = {k: v[1: n + 1] for k, v in rust.items()}
    heavy = {k: v[: len(later["t"])] for k, v in heavy.items()}
    rms, worst = hc.rms_position_difference(heavy, later), hc.max_abs(heavy, later, hc.POS)
    print(f"heavy 0..{HEAVY_STOP:g} s: RMS path difference {rms:.4g} m, max {worst:.4g} m")
    assert rms == pytest.approx(HEAVY_RMS, rel=0.05)
    assert worst == pytest.approx(HEAVY_MAX, rel=0.05)


HEAVY_RMS, HEAVY_MAX = 2.165e-3, 6.39e-3  # measured, 0..10 s (module doc)


def free_fall_kick_peak(h: float, c: float = 0.1, k: float = 0.3 + 0.1) -> tuple[float, float]:
    """(peak |e_z|, time of the peak) of the linear z loop (c = c_z, k = beta_z + eps_z) after
    a velocity kick of -g h at t = 0 (module doc)."""
    t = np.log(k / c) / (k - c)
    return G * h * (np.exp(-c * t) - np.exp(-k * t)) / (k - c), float(t)
