"""The controller options of issue 15 (docs/equations.md section 8) in fmpy:
- fmpy's validate_fmu accepts both modelDescriptions with the new variables (profile, method 4
  se3, the option parameters, the health outputs), whose defaults are the paper's;
- QuadrotorClosedLoop with profile = deployable flies the PX4 preset realistic case (rigid body,
  rotors, medium noise, one sample of delay, 2 ms, wind with turbulence; the case of
  quadrotor::realistic without its payload, which a preset does not take) without divergence,
  and so does method 4 (SE(3)); the health fractions are fractions.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import FMU_DIR, require_fmu

CLOSED_LOOP_FMU = FMU_DIR / "QuadrotorClosedLoop.fmu"
CONTROLLER_FMU = FMU_DIR / "SmcBpController.fmu"
OPTIONS = {"thrust_min": "0", "thrust_max": "0", "tilt_max": "0", "torque_max_x": "0", "torque_max_y": "0",
           "torque_max_z": "0", "anti_windup": "false", "k_iz": "0", "k_ixy": "0", "per_second_tuning": "false",
           "any_heading": "false", "wrap_yaw_error": "false", "rate_filter_tau": "0", "profile": "1"}
HEALTH = ["thrust_limited", "tilt_limited", "tuning_frozen", "thrust_limited_fraction", "tilt_limited_fraction",
          "tuning_frozen_fraction"]
# The realistic case (docs/equations.md section 8.10) on the PX4 SIH preset.
REALISTIC = {"vehicle": 2, "dynamics": 2, "actuation": 2, "control_period": 0.002, "max_step": 0.001,
             "noise_pos": 2e-3, "noise_angle": 2e-3, "noise_vel": 1e-2, "noise_rate": 1e-2, "sensor_delay": 1,
             "sensor_seed": 1, "wind_mean_x": 1.0, "wind_mean_y": 0.5, "turb_sigma_u": 0.3925956334661034,
             "turb_sigma_v": 0.3925956334661034, "turb_sigma_w": 0.2, "turb_length_u": 23.05480061160221,
             "turb_length_v": 23.05480061160221, "turb_length_w": 3.048, "turb_airspeed": 1.1,
             "turb_sample": 0.002, "turb_seed": 7}


@pytest.mark.parametrize("path", [CLOSED_LOOP_FMU, CONTROLLER_FMU], ids=lambda p: p.stem)
def test_validate_fmu_and_the_new_variables(path):
    fmu = require_fmu(path)
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    by_name = {v.name: v for v in md.modelVariables}
    for name, start in OPTIONS.items():
        assert str(by_name[name].start).lower() == start, name
        assert by_name[name].causality == "parameter", name
    assert by_name["profile"].type == "Enumeration"
    assert "keeps its own value" in by_name["profile"].description
    methods = {t.name: t for t in md.typeDefinitions}["Method"]
    assert [(i.name, i.value) for i in methods.items][-1] == ("se3", "4")
    assert set(HEALTH) <= {n for n, v in by_name.items() if v.causality == "output"}


@pytest.mark.parametrize("method", [3, 4], ids=["improved_bp_deployable", "se3"])
def test_the_realistic_case_flies_without_divergence(method):
    fmu = require_fmu(CLOSED_LOOP_FMU)
    start = dict(REALISTIC, profile=2, method=method)
    res = simulate_fmu(str(fmu), stop_time=20.0, output_interval=0.02, start_values=start,
                       output=["x", "y", "z", "x_d", "y_d", "z_d", "max_abs_ex", "max_abs_ey", "max_abs_ez",
                               "sat_fraction", *HEALTH])
    assert len(res) == 1001
    for name in res.dtype.names:
        assert np.all(np.isfinite(res[name])), name
    # Tracking: bounded errors all the way (the paper law without the options crashes here).
    worst = max(res["max_abs_ex"][-1], res["max_abs_ey"][-1], res["max_abs_ez"][-1])
    assert worst < 0.5, f"max |e| = {worst} m"
    for name in ["sat_fraction", *HEALTH[3:]]:
        assert 0.0 <= res[name][-1] <= 1.0, name
    assert res["sat_fraction"][-1] < 0.05, "rotors saturated less than 5 % of the time"
