"""QuadrotorPlant through fmpy's low-level FMU2Slave: several instances in one process, FMU state
get/set and serialization, and rejected calls (fmi2Error, a log message, no side effect).

Every comparison here is bit-for-bit (np.array_equal): the same calls on the same deterministic
model must give the same doubles."""

from __future__ import annotations

import math
import re
from ctypes import byref

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Error

from plant_harness import STATES, Plant, inputs_a, inputs_b

H = 1e-3
N = 400  # steps of a reference run (0.4 s)


@pytest.fixture
def make_plant(plant_unzipdir, plant_md):
    """Plant factory; every instance is freed at the end of the test."""
    made: list[Plant] = []

    def make(name: str = "plant") -> Plant:
        p = Plant(plant_unzipdir, plant_md, name)
        made.append(p)
        return p

    yield make
    for p in reversed(made):
        p.close()


PARAMS_B_CHANGES = {"m": 2.2, "Ix": 0.9, "Iy": 1.4, "Iz": 1.9, "l": 0.3}


def params_b(plant_params):
    return {**plant_params, **PARAMS_B_CHANGES}


def solo_run(make_plant, params, inputs, n=N, overrides=None):
    with make_plant("solo") as p:
        p.initialize(overrides, inputs(0.0, params))
        return p.run(n, H, inputs, params)


def test_reference_run_is_nontrivial(make_plant, plant_params):
    traj = solo_run(make_plant, plant_params, inputs_a)
    assert np.all(np.isfinite(traj))
    # every state moved: the gyroscopic coupling is exercised, not just double integrators
    assert np.all(np.abs(traj[-1]) > 1e-8), dict(zip(STATES, traj[-1]))


def test_solo_run_is_deterministic(make_plant, plant_params):
    a1 = solo_run(make_plant, plant_params, inputs_a)
    a2 = solo_run(make_plant, plant_params, inputs_a)
    assert np.array_equal(a1, a2)


def test_two_instances_are_independent(make_plant, plant_params):
    pa, pb = plant_params, params_b(plant_params)
    solo_a = solo_run(make_plant, pa, inputs_a)
    solo_b = solo_run(make_plant, pb, inputs_b, overrides=PARAMS_B_CHANGES)
    assert not np.array_equal(solo_a, solo_b)

    a = make_plant("A")
    b = make_plant("B")
    a.initialize(None, inputs_a(0.0, pa))
    b.initialize(PARAMS_B_CHANGES, inputs_b(0.0, pb))
    ta, tb = [a.states()], [b.states()]
    for k in range(N):
        # interleaved: set A, set B, step B, read A, step A, read B
        a.set_inputs(inputs_a(a.time, pa))
        b.set_inputs(inputs_b(b.time, pb))
        if k == N // 2:
            # a rejected call on B is logged to B only, and changes nothing
            with pytest.raises(FMICallException):
                b.set(U1=math.nan)
            assert len(b.errors()) == 1 and a.log == []
            b.log.clear()
        b.step(H)
        a_before = a.states()
        assert np.array_equal(a_before, ta[-1]), f"stepping B changed A at step {k}"
        a.step(H)
        tb.append(b.states())
        ta.append(a.states())
    assert np.array_equal(np.array(ta), solo_a)
    assert np.array_equal(np.array(tb), solo_b)
    assert b.get(["m"])[0] == 2.2 and a.get(["m"])[0] == pa["m"]
    assert a.errors() == [] and b.errors() == []


def test_instances_can_be_freed_in_any_order(make_plant, plant_params):
    pa = plant_params
    solo_a = solo_run(make_plant, pa, inputs_a, n=50)
    first = make_plant("first")
    second = make_plant("second")
    first.initialize()
    second.initialize(None, inputs_a(0.0, pa))
    first.close()
    assert np.array_equal(second.run(50, H, inputs_a, pa), solo_a)


def test_get_set_fmu_state_restores_run_exactly(make_plant, plant_params):
    pa = plant_params
    p = make_plant()
    p.initialize(None, inputs_a(0.0, pa))
    p.run(N // 2, H, inputs_a, pa)
    t1, k1 = p.time, p.k
    x1 = p.states()
    u1 = p.get(["U1", "U2", "U3", "U4"])
    state = p.fmu.getFMUstate()
    first = p.run(N, H, inputs_a, pa)
    assert not np.array_equal(first[-1], x1)

    p.fmu.setFMUstate(state)
    p.k = k1  # the host's clock goes back with the FMU's
    assert p.last_successful_time() == t1
    assert np.array_equal(p.states(), x1)
    assert np.array_equal(p.get(["U1", "U2", "U3", "U4"]), u1)
    again = p.run(N, H, inputs_a, pa)
    assert np.array_equal(again, first)

    # the same state object can be restored twice
    p.fmu.setFMUstate(state)
    p.k = k1
    assert np.array_equal(p.run(N, H, inputs_a, pa), first)
    p.fmu.freeFMUstate(state)
    assert p.errors() == []


def test_get_fmu_state_reuses_the_given_state(make_plant, plant_params):
    p = make_plant()
    p.initialize(None, inputs_a(0.0, plant_params))
    state = p.fmu.getFMUstate()
    p.run(10, H, inputs_a, plant_params)
    x = p.states()
    # fmi2GetFMUstate into an existing state overwrites it (FMI 2.0 §2.1.8)
    p.fmu.fmi2GetFMUstate(p.fmu.component, byref(state))
    p.run(10, H, inputs_a, plant_params)
    p.fmu.setFMUstate(state)
    assert np.array_equal(p.states(), x)
    p.fmu.freeFMUstate(state)


def test_serialized_state_round_trips(make_plant, plant_params):
    pa = plant_params
    p = make_plant("source")
    p.initialize(None, inputs_a(0.0, pa))
    p.run(N // 2, H, inputs_a, pa)
    k1 = p.k
    state = p.fmu.getFMUstate()
    data = p.fmu.serializeFMUstate(state)
    assert isinstance(data, bytes) and len(data) > 0
    expected = p.run(N, H, inputs_a, pa)

    # deserialize -> serialize gives the same bytes
    state2 = p.fmu.deSerializeFMUstate(data)
    assert p.fmu.serializeFMUstate(state2) == data
    # serializing the same point twice gives the same bytes
    assert p.fmu.serializeFMUstate(state) == data

    # restored into the same instance
    p.fmu.setFMUstate(state2)
    p.k = k1
    assert np.array_equal(p.run(N, H, inputs_a, pa), expected)

    # restored into a fresh instance that was never initialized
    q = make_plant("target")
    state3 = q.fmu.deSerializeFMUstate(data)
    q.fmu.setFMUstate(state3)
    q.t0, q.k, q.h = 0.0, k1, H
    assert np.array_equal(q.run(N, H, inputs_a, pa), expected)
    for s in (state, state2):
        p.fmu.freeFMUstate(s)
    q.fmu.freeFMUstate(state3)
    assert p.errors() == [] and q.errors() == []


def test_corrupt_serialized_state_is_rejected(make_plant, plant_params):
    pa = plant_params
    p = make_plant()
    p.initialize(None, inputs_a(0.0, pa))
    p.run(20, H, inputs_a, pa)
    good = p.fmu.serializeFMUstate(p.fmu.getFMUstate())
    x = p.states()
    for bad in (good[:-1], b"XXXX" + good[4:], good + b"\0"):
        p.log.clear()
        with pytest.raises(FMICallException) as e:
            p.fmu.deSerializeFMUstate(bad)
        assert e.value.status == fmi2Error
        assert len(p.errors()) == 1, p.log
        assert np.array_equal(p.states(), x)
    # still steps normally
    p.run(5, H, inputs_a, pa)


# --- rejected calls ---------------------------------------------------------------------------

UNKNOWN_VR = 999_999


def _bad_nan_input(p: Plant):
    p.set(U1=math.nan)


def _bad_nan_among_good(p: Plant):
    # the valid U2 in the same call must not be applied either
    p.fmu.setReal([p.vr["U2"], p.vr["U1"]], [5.0, math.nan])


def _bad_unknown_vr(p: Plant):
    p.fmu.setReal([p.vr["U3"], UNKNOWN_VR], [5.0, 1.0])


def _bad_negative_mass(p: Plant):
    p.set(m=-1.0)


def _bad_inf_input(p: Plant):
    p.set(U4=math.inf)


# (call, when, pattern the error message must match)
REJECTIONS = {
    "nan-input": (_bad_nan_input, "stepping", r"\bU1\b.*\bnan\b"),
    "nan-among-valid": (_bad_nan_among_good, "stepping", r"\bU1\b.*\bnan\b"),
    "inf-input": (_bad_inf_input, "stepping", r"\bU4\b.*\binf"),
    "unknown-vr": (_bad_unknown_vr, "stepping", rf"\b{UNKNOWN_VR}\b"),
    "negative-mass": (_bad_negative_mass, "instantiated", r"\bm = -1(\.0*)?\b"),
    "negative-mass-init-mode": (_bad_negative_mass, "initialization", r"\bm = -1(\.0*)?\b"),
}


@pytest.mark.parametrize("case", list(REJECTIONS))
def test_rejected_set_raises_logs_and_changes_nothing(make_plant, plant_params, case):
    bad_call, when, pattern = REJECTIONS[case]
    pa = plant_params
    reference = solo_run(make_plant, pa, inputs_a)

    p = make_plant("victim")

    def attempt():
        p.log.clear()
        with pytest.raises(FMICallException) as e:
            bad_call(p)
        assert e.value.status == fmi2Error
        assert e.value.function == "fmi2SetReal"
        errors = p.errors()
        assert len(errors) == 1, [str(m) for m in p.log]
        assert errors[0].instance == "victim"
        assert errors[0].category == "logStatusError"
        assert re.search(pattern, errors[0].message, re.IGNORECASE), errors[0].message

    if when == "instantiated":
        p.fmu.setupExperiment(startTime=0.0)
        attempt()
        p.fmu.enterInitializationMode()
        p.set_inputs(inputs_a(0.0, pa))
        p.fmu.exitInitializationMode()
        traj = p.run(N, H, inputs_a, pa)
    elif when == "initialization":
        p.fmu.setupExperiment(startTime=0.0)
        p.fmu.enterInitializationMode()
        attempt()
        p.set_inputs(inputs_a(0.0, pa))
        p.fmu.exitInitializationMode()
        traj = p.run(N, H, inputs_a, pa)
    else:
        p.initialize(None, inputs_a(0.0, pa))
        first = p.run(N // 2, H, inputs_a, pa)
        # inputs for the next step are set, then the bad call: they must survive it
        p.set_inputs(inputs_a(p.time, pa))
        attempt()
        p.step(H)
        rest = p.run(N - N // 2 - 1, H, inputs_a, pa)
        traj = np.vstack([first, rest])
    assert np.array_equal(traj, reference)
    assert p.get(["m"])[0] == pa["m"]


def test_fixed_parameter_cannot_be_set_while_stepping(make_plant, plant_params):
    p = make_plant()
    p.initialize(None, inputs_a(0.0, plant_params))
    p.run(3, H, inputs_a, plant_params)
    with pytest.raises(FMICallException):
        p.set(m=2.0)
    (msg,) = p.errors()
    assert re.search(r"\bm\b", msg.message), msg.message
    assert p.get(["m"])[0] == plant_params["m"]
    p.run(3, H, inputs_a, plant_params)


def test_do_step_at_wrong_time_is_rejected(make_plant, plant_params):
    pa = plant_params
    reference = solo_run(make_plant, pa, inputs_a, n=20)
    p = make_plant()
    p.initialize(None, inputs_a(0.0, pa))
    first = p.run(10, H, inputs_a, pa)
    p.set_inputs(inputs_a(p.time, pa))
    with pytest.raises(FMICallException):
        p.fmu.doStep(currentCommunicationPoint=p.time + 0.5, communicationStepSize=H)
    (msg,) = p.errors()
    assert "fmi2DoStep" in msg.message
    rest = p.run(10, H, inputs_a, pa)
    assert np.array_equal(np.vstack([first, rest[1:]]), reference)


# --- lifecycle --------------------------------------------------------------------------------


def test_reset_gives_a_fresh_instance(make_plant, plant_params):
    pa, pb = plant_params, params_b(plant_params)
    reference = solo_run(make_plant, pa, inputs_a)
    p = make_plant()
    p.initialize(PARAMS_B_CHANGES, inputs_b(0.0, pb))
    p.run(N, H, inputs_b, pb)
    p.fmu.reset()
    # parameters and states are back at their start values
    p.initialize(None, inputs_a(0.0, pa))
    assert p.get(["m"])[0] == pa["m"]
    assert np.array_equal(p.run(N, H, inputs_a, pa), reference)
    assert p.errors() == []


def test_failed_step_keeps_state_and_reset_recovers(make_plant, plant_params):
    pa = plant_params
    reference = solo_run(make_plant, pa, inputs_a)
    p = make_plant()
    p.initialize(None, inputs_a(0.0, pa))
    p.run(10, H, inputs_a, pa)
    x = p.states()
    p.set(U1=1e12)  # accepted, but flies out of the |position| <= 1e4 m box within one step
    with pytest.raises(FMICallException) as e:
        p.step(H)
    assert e.value.status == fmi2Error
    (msg,) = p.errors()
    assert re.search(r"\bz\b.*runaway", msg.message), msg.message
    assert np.array_equal(p.states(), x), "the state before the failed step must be kept"
    with pytest.raises(FMICallException):  # no further steps in state Error
        p.fmu.doStep(currentCommunicationPoint=p.time, communicationStepSize=H)
    p.fmu.reset()
    p.log.clear()
    p.initialize(None, inputs_a(0.0, pa))
    assert np.array_equal(p.run(N, H, inputs_a, pa), reference)
    assert p.errors() == []


def test_initial_state_start_values_and_start_time(make_plant, plant_params):
    """x(t0), z(t0), z_dot(t0) set before initialization: ballistic flight from there,
    with a start time other than 0 and varying communication steps (some sub-stepped)."""
    g = plant_params["g"]
    p = make_plant()
    t0 = 2.0
    p.fmu.setupExperiment(startTime=t0)
    p.set(x=-3.0, z=5.0, z_dot=1.5, x_dot=0.25)
    p.fmu.enterInitializationMode()
    p.fmu.exitInitializationMode()
    p.t0 = t0
    steps = [1e-3, 2e-3, 0.5e-3, 0.1, 0.0375, 1e-3] * 5
    t_host = t0
    for h in steps:
        p.step(h)
        t_host += h
    t = sum(steps)
    assert p.last_successful_time() == pytest.approx(t0 + t, rel=0, abs=1e-12)
    assert p.last_successful_time() == pytest.approx(t_host, rel=0, abs=1e-12)
    x, z, x_dot, z_dot = p.get(["x", "z", "x_dot", "z_dot"])
    n_sub = 5 * (1 + 2 + 1 + 100 + 38 + 1)  # RK4 sub-steps (max_step = 1 ms)
    tol = 8 * n_sub * np.finfo(float).eps * 10.0
    assert z == pytest.approx(5.0 + 1.5 * t - g * t**2 / 2, rel=0, abs=tol)
    assert z_dot == pytest.approx(1.5 - g * t, rel=0, abs=tol)
    assert x == pytest.approx(-3.0 + 0.25 * t, rel=0, abs=tol)
    assert x_dot == 0.25
    assert p.errors() == []


def test_parameter_set_in_initialization_mode_is_used(make_plant, plant_params):
    """m set in Initialization Mode acts like m set before it (same thrust history, so a
    different mass gives a different flight)."""
    pa = plant_params
    default_m = solo_run(make_plant, pa, inputs_a)
    set_before = solo_run(make_plant, pa, inputs_a, overrides={"m": 2.2})
    assert not np.array_equal(set_before, default_m)
    p = make_plant()
    p.fmu.setupExperiment(startTime=0.0)
    p.fmu.enterInitializationMode()
    p.set(m=2.2)
    p.set_inputs(inputs_a(0.0, pa))
    p.fmu.exitInitializationMode()
    assert np.array_equal(p.run(N, H, inputs_a, pa), set_before)
