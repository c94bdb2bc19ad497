"""Closed-loop-free runs of QuadrotorPlant through fmpy's simulate_fmu (Co-Simulation), checked
against closed forms.

With constant inputs and phi = theta = 0 the plant reduces to double integrators with constant
acceleration. Classical RK4 integrates polynomials of degree <= 4 exactly, so the only error left
is floating-point rounding: each RK4 sub-step adds a few ulps of the largest magnitude involved.
The tolerances below are that rounding budget, `ROUNDING_ULPS` per step times the number of
steps, not a fitted number; a wrong coefficient, a dropped RK4 stage or a time-grid slip shows up
many orders of magnitude above it.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu

from plant_harness import INPUTS, STATES

EPS = np.finfo(float).eps
ROUNDING_ULPS = 8
H = 1e-3  # communication step = fmpy's output_interval in CS mode


def rounding_tol(n_steps: int, scale: float) -> float:
    return ROUNDING_ULPS * n_steps * EPS * max(abs(scale), 1.0)


def input_table(**u: float) -> np.ndarray:
    """Constant inputs U1..U4 (0 unless given) as fmpy's input table.

    One row, which fmpy holds for the whole run. (With two equal rows fmpy interpolates
    w*a + (1-w)*a, which moves the value by an ulp now and then: not a constant input.)"""
    table = np.zeros(1, dtype=[("time", np.float64)] + [(n, np.float64) for n in INPUTS])
    for name, value in u.items():
        assert name in INPUTS, name
        table[name] = value
    return table


def simulate(fmu, stop: float, start_values=None, **u: float):
    result = simulate_fmu(
        str(fmu),
        start_time=0.0,
        stop_time=stop,
        output_interval=H,
        input=input_table(**u),
        output=STATES + INPUTS,
        start_values=start_values or {},
    )
    n = round(stop / H)
    assert len(result) == n + 1, f"expected {n + 1} samples, got {len(result)}"
    np.testing.assert_allclose(result["time"], np.arange(n + 1) * H, rtol=0, atol=1e-12)
    for name in INPUTS:
        assert np.all(result[name] == u.get(name, 0.0)), f"{name} did not reach the FMU unchanged"
    return result


def assert_all_zero(result, names, atol):
    for name in names:
        worst = np.max(np.abs(result[name]))
        assert worst <= atol, f"{name} reached {worst:g} (allowed {atol:g})"


def test_hover_keeps_every_state_at_rest(plant_fmu, plant_params):
    p = plant_params
    stop = 10.0
    r = simulate(plant_fmu, stop, U1=p["m"] * p["g"])
    assert_all_zero(r, STATES, atol=1e-12)


def test_free_fall_matches_closed_form(plant_fmu, plant_params):
    g = plant_params["g"]
    stop = 3.0
    n = round(stop / H)
    r = simulate(plant_fmu, stop)
    t = r["time"]
    z_exact = -g * t**2 / 2
    vz_exact = -g * t
    np.testing.assert_allclose(r["z"], z_exact, rtol=0, atol=rounding_tol(n, g * stop**2 / 2))
    np.testing.assert_allclose(r["z_dot"], vz_exact, rtol=0, atol=rounding_tol(n, g * stop))
    assert r["z"][-1] == pytest.approx(-g * stop**2 / 2, rel=1e-12)  # it did fall
    assert_all_zero(r, [s for s in STATES if s not in ("z", "z_dot")], atol=0.0)


def test_pure_yaw_torque_matches_closed_form(plant_fmu, plant_params):
    p = plant_params
    u4 = 0.05
    stop = 2.0
    n = round(stop / H)
    r = simulate(plant_fmu, stop, U1=p["m"] * p["g"], U4=u4)
    t = r["time"]
    alpha = p["d"] * u4 / p["Iz"]
    psi_exact = alpha * t**2 / 2
    np.testing.assert_allclose(r["psi"], psi_exact, rtol=0, atol=rounding_tol(n, alpha * stop**2 / 2))
    np.testing.assert_allclose(r["psi_dot"], alpha * t, rtol=0, atol=rounding_tol(n, alpha * stop))
    assert r["psi"][-1] > 0.01  # it did turn
    # Yaw alone moves nothing else (the gyroscopic terms need two non-zero rates).
    assert_all_zero(r, [s for s in STATES if s not in ("psi", "psi_dot")], atol=1e-12)


def test_mass_start_value_scales_thrust_acceleration(plant_fmu, plant_params):
    """m set before initialization (fmpy applies start values in Instantiated): doubling m
    halves the thrust acceleration U1/m for the same thrust."""
    p = plant_params
    m0 = p["m"]
    m1 = 2.0 * m0
    thrust = 2.0 * m0 * p["g"]  # climbs at +g with the default mass, hovers with twice the mass
    stop = 2.0
    n = round(stop / H)
    r0 = simulate(plant_fmu, stop, U1=thrust)
    r1 = simulate(plant_fmu, stop, start_values={"m": m1}, U1=thrust)
    t = r0["time"]
    for r, m in ((r0, m0), (r1, m1)):
        a = thrust / m - p["g"]
        np.testing.assert_allclose(r["z"], a * t**2 / 2, rtol=0, atol=rounding_tol(n, p["g"] * stop**2 / 2))
        np.testing.assert_allclose(r["z_dot"], a * t, rtol=0, atol=rounding_tol(n, p["g"] * stop))
    # Thrust acceleration = z_dot/t + g: exactly halved.
    a0 = r0["z_dot"][-1] / stop + p["g"]
    a1 = r1["z_dot"][-1] / stop + p["g"]
    assert a0 == pytest.approx(thrust / m0, rel=1e-12)
    assert a1 / a0 == pytest.approx(0.5, rel=1e-12)
    assert r0["z"][-1] == pytest.approx(p["g"] * stop**2 / 2, rel=1e-12)  # climbed with +g
    assert abs(r1["z"][-1]) < 1e-9  # and hovers with twice the mass
