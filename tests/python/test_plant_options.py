"""QuadrotorPlant's options of issue 14 through fmpy (docs/plant-options.md): the defaults give
today's bits, the presets and options simulate, the FMU validates, bad values are refused.

The Rust tests (tests/plant_options.rs) check each option's behaviour against closed forms and
the domain crate; these check that a Python host reaches them through the packaged FMU.
"""

from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from plant_harness import STATES, Plant, inputs_a

# sha256 of the (2001 x 12) little-endian float64 state history of `default_trace`, computed
# with the QuadrotorPlant.fmu packaged from commit c0f6f58, before the options existed. Any
# change of the default plant's bits changes it.
TODAYS_DEFAULT_TRACE = "3cae68356074191b83f11468bbbfddc5bbc1611491f7bccee6d39066236dfa96"

MEAS = [f"meas_{n}" for n in STATES + ["p", "q", "r"]]
W_CMD = ["w1", "w2", "w3", "w4"]
SPEEDS = ["rotor1_speed", "rotor2_speed", "rotor3_speed", "rotor4_speed"]
QUAT = ["q0", "q1", "q2", "q3"]
H = 1e-3


def default_trace(plant: Plant, ints: dict[str, int] | None = None) -> np.ndarray:
    for name, value in (ints or {}).items():
        plant.fmu.setInteger([plant.vr[name]], [value])
    plant.initialize(params={"z": 1.0, "phi": 0.05, "psi_dot": 0.1})
    return plant.run(2000, H, inputs_a, {"m": 1.1, "g": 9.8})


def digest(a: np.ndarray) -> str:
    return hashlib.sha256(np.ascontiguousarray(a, dtype="<f8").tobytes()).hexdigest()


def test_the_default_trace_is_todays(plant_unzipdir, plant_md):
    with Plant(plant_unzipdir, plant_md, "default") as p:
        trace = default_trace(p)
        meas = p.get(MEAS)
        assert np.array_equal(meas[:12], trace[-1]), "meas_* are the state with the default sensors"
        assert np.all(p.get(SPEEDS) == 0.0)
        assert not p.errors()
    assert digest(trace) == TODAYS_DEFAULT_TRACE
    # The Enumerations given their default values explicitly: the same bits.
    with Plant(plant_unzipdir, plant_md, "explicit") as p:
        explicit = default_trace(p, {"dynamics": 1, "actuation": 1, "vehicle": 1, "turb_form": 1, "sensor_delay": 0})
    assert np.array_equal(trace, explicit)


def test_the_default_simulate_fmu_run_is_the_paper_plant(plant_fmu):
    r = simulate_fmu(str(plant_fmu), stop_time=1.0, output_interval=H, start_values={"z": 2.0})
    # Free fall (U = 0): RK4 is exact for constant acceleration, rounding only.
    t = r["time"]
    np.testing.assert_allclose(r["z"], 2.0 - 9.8 * t**2 / 2, rtol=0, atol=1e-11)
    np.testing.assert_array_equal(r["meas_z"], r["z"])


def crazyflie_hover_speed() -> float:
    return math.sqrt(0.0282 * 9.8 / (4 * 2.3e-8))


def test_a_crazyflie_with_rigid_body_dynamics_and_rotors_hovers(plant_fmu):
    w = crazyflie_hover_speed()
    table = np.array([(0.0, w, w, w, w)], dtype=[("time", np.float64)] + [(n, np.float64) for n in W_CMD])
    r = simulate_fmu(
        str(plant_fmu),
        stop_time=2.0,
        output_interval=H,
        start_values={"vehicle": 3, "dynamics": 2, "actuation": 2, "z": 1.0, "m": 7.0},
        input=table,
        output=STATES + SPEEDS + QUAT,
    )
    # The preset's mass (0.0282 kg, not the m given) with its hover speeds: still to rounding.
    assert np.max(np.abs(r["z"] - 1.0)) < 1e-9
    assert np.max(np.abs(r["phi"])) < 1e-9 and np.max(np.abs(r["theta"])) < 1e-9
    for s in SPEEDS:
        np.testing.assert_allclose(r[s], w, rtol=1e-12)
    norm = sum(r[q] ** 2 for q in QUAT)
    np.testing.assert_allclose(norm, 1.0, rtol=0, atol=1e-14)


EVERYTHING = {
    "vehicle": 2,
    "dynamics": 2,
    "actuation": 2,
    "ground": True,
    "wind_mean_x": 2.0,
    "gust_start": 0.5,
    "gust_duration": 1.0,
    "gust_amp_y": 3.0,
    "turb_sigma_u": 1.0,
    "turb_sigma_v": 1.0,
    "turb_sigma_w": 0.5,
    "turb_form": 2,
    "turb_seed": -3,
    "noise_pos": 0.02,
    "noise_angle": 0.01,
    "noise_vel": 0.05,
    "noise_rate": 0.02,
    "bias_z": 0.5,
    "sensor_delay": 5,
    "sensor_seed": 42,
    "z": 0.2,
}


def simulate_everything(plant_fmu, **extra):
    w = math.sqrt(1.0 * 9.8 / (4 * 5e-6))  # px4_sih_1kg hover speed
    table = np.array([(0.0, w, w, w, w)], dtype=[("time", np.float64)] + [(n, np.float64) for n in W_CMD])
    return simulate_fmu(
        str(plant_fmu),
        stop_time=3.0,
        output_interval=H,
        start_values={**EVERYTHING, **extra},
        input=table,
        output=STATES + MEAS + SPEEDS + ["wind_model_x", "wind_model_y", "wind_model_z"],
    )


def test_every_option_at_once_simulates_reproducibly(plant_fmu):
    a = simulate_everything(plant_fmu)
    b = simulate_everything(plant_fmu)
    assert np.array_equal(np.asarray(a.tolist()), np.asarray(b.tolist())), "same seeds, same run"
    c = simulate_everything(plant_fmu, sensor_seed=43)
    assert np.array_equal(a["x"], c["x"]), "the sensor seed does not change the motion"
    assert not np.array_equal(a["meas_x"], c["meas_x"])
    d = simulate_everything(plant_fmu, turb_seed=4)
    assert not np.array_equal(a["x"], d["x"]), "the turbulence seed changes the motion (drag)"
    # The wind carries the vehicle (preset drag 1 N/(m/s)), the floor holds it.
    assert a["x"][-1] > 0.5 and a["y"][-1] > 0.1
    assert np.min(a["z"]) >= 0.0
    # The measurement: 5 samples late, biased and noisy.
    n = 5
    err = a["meas_z"][n:] - a["z"][:-n]
    assert abs(np.mean(err) - 0.5) < 4.5 * 0.02 / math.sqrt(len(err))
    assert abs(np.std(err) - 0.02) < 4.5 * 0.02 / math.sqrt(2 * len(err))


def test_the_fmu_validates_and_declares_the_options(plant_fmu, plant_md):
    assert validate_fmu(str(plant_fmu)) == []
    v = {x.name: x for x in plant_md.modelVariables}
    assert v["vehicle"].type == "Enumeration" and v["vehicle"].declaredType.name == "Vehicle"
    assert [i.name for i in v["vehicle"].declaredType.items] == ["paper", "px4_sih_1kg", "crazyflie2"]
    assert v["ground"].type == "Boolean"
    assert v["turb_seed"].type == "Integer" and v["sensor_delay"].max == "100"
    outputs = [x.name for x in plant_md.modelVariables if x.causality == "output"]
    assert [u.variable.name for u in plant_md.outputs] == outputs
    for name in MEAS + SPEEDS + QUAT + ["p", "q", "r", "wind_model_x"]:
        assert name in outputs and v[name].initial == "calculated"
    # The first 25 variables are today's, with today's value references.
    assert [x.valueReference for x in plant_md.modelVariables[:25]] == list(range(25))
    assert [x.name for x in plant_md.modelVariables[:12]] == STATES


@pytest.mark.parametrize(
    ("name", "value", "setter"),
    [
        ("vehicle", 7, "setInteger"),
        ("sensor_delay", 101, "setInteger"),
        ("tau_motor", -1.0, "setReal"),
        ("noise_rate", float("nan"), "setReal"),
    ],
)
def test_invalid_values_are_refused_with_a_message(plant_unzipdir, plant_md, name, value, setter):
    with Plant(plant_unzipdir, plant_md, "bad") as p:
        with pytest.raises(FMICallException):
            getattr(p.fmu, setter)([p.vr[name]], [value])
        errors = [m.message for m in p.errors()]
        shown = "NaN" if value != value else f"{value:g}"
        assert len(errors) == 1 and f"variable {name} = {shown} rejected" in errors[0], errors
        # Nothing changed: the default run follows.
        assert digest(default_trace(p)) == TODAYS_DEFAULT_TRACE
