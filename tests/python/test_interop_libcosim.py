"""A second, independent importer: libcosim (through libcosimpy, which loads FMUs with the FMI
Library) runs the QuadrotorPlant FMU. Same closed forms as with fmpy."""

from __future__ import annotations

import numpy as np
import pytest
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimManipulator import CosimManipulator
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave

from plant_harness import STATES

H_NS = 1_000_000  # 1 ms
EPS = np.finfo(float).eps


@pytest.fixture(autouse=True)
def quiet_libcosim():
    log_output_level(CosimLogLevel.WARNING)


def run(fmu, stop_s: float, inputs: dict[str, float] | None = None, md=None):
    ex = CosimExecution.from_step_size(step_size=H_NS)
    idx = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(fmu), instance_name="plant"))
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    if inputs:
        man = CosimManipulator.create_override()
        ex.add_manipulator(manipulator=man)
        assert man.slave_real_values(idx, [refs[n] for n in inputs], list(inputs.values()))
    assert ex.simulate_until(target_time=round(stop_s * 1e9))
    status = ex.status()
    assert status.current_time == round(stop_s * 1e9)
    return dict(zip(STATES, obs.last_real_values(idx, [refs[n] for n in STATES])))


def test_libcosim_free_fall(plant_fmu, plant_params):
    g = plant_params["g"]
    x = run(plant_fmu, 1.0)
    n = 1000
    assert x["z"] == pytest.approx(-g / 2, rel=0, abs=8 * n * EPS * g)
    assert x["z_dot"] == pytest.approx(-g, rel=0, abs=8 * n * EPS * g)
    assert all(x[s] == 0.0 for s in STATES if s not in ("z", "z_dot"))


def test_libcosim_hover(plant_fmu, plant_params):
    p = plant_params
    x = run(plant_fmu, 1.0, {"U1": p["m"] * p["g"]})
    assert all(abs(v) <= 1e-12 for v in x.values()), x
