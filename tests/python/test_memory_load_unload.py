"""Repeated load / instantiate / simulate / save-restore / free / unload of every FMU in one
fmpy process must not grow the process's resident memory beyond a small bound.

Each cycle dlopens the FMU's shared library again (a fresh FMU2Slave), so a leak per instance,
per FMU state or per library load accumulates. The bound (4 MiB over the 180 cycles after a
warm-up of 20) leaves room for the allocator's and Python's own caching (measured: 0.04-0.9 MiB,
growing sub-linearly: 1.5 MiB after 980 cycles for the first model loaded) while catching any
per-cycle leak above ~23 KiB; valgrind (scripts/valgrind.sh) checks the byte-exact picture.
"""

from __future__ import annotations

import os
import shutil

import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from conftest import FMU_DIR, require_fmu

CYCLES = 200
WARMUP = 20
BOUND_BYTES = 4 * 1024 * 1024


def rss_bytes() -> int:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


@pytest.mark.parametrize("model", ["QuadrotorPlant", "SmcBpController", "ReferenceTrajectory", "QuadrotorClosedLoop"])
def test_repeated_load_unload_does_not_grow_resident_memory(model):
    path = require_fmu(FMU_DIR / f"{model}.fmu")
    md = read_model_description(str(path))
    unzipdir = extract(str(path))
    try:
        step = 0.01 if model == "QuadrotorClosedLoop" else 0.001
        start = None
        for i in range(CYCLES):
            fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                            modelIdentifier=md.coSimulation.modelIdentifier, instanceName=f"m{i}")
            fmu.instantiate()
            fmu.setupExperiment(startTime=0.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            for k in range(20):
                fmu.doStep(currentCommunicationPoint=k * step, communicationStepSize=step)
            state = fmu.getFMUstate()
            blob = fmu.serializeFMUstate(state)
            fmu.doStep(currentCommunicationPoint=20 * step, communicationStepSize=step)
            fmu.setFMUstate(state)
            fmu.freeFMUstate(state)
            restored = fmu.deSerializeFMUstate(blob)
            fmu.setFMUstate(restored)
            fmu.freeFMUstate(restored)
            fmu.terminate()
            fmu.freeInstance()
            fmu.freeLibrary()
            if i == WARMUP:
                start = rss_bytes()
        growth = rss_bytes() - start
        print(f"{model}: RSS growth over {CYCLES - WARMUP} cycles: {growth} bytes")
        assert growth < BOUND_BYTES, f"{model}: resident memory grew by {growth} bytes over {CYCLES - WARMUP} cycles"
    finally:
        shutil.rmtree(unzipdir, ignore_errors=True)
