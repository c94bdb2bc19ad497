#!/usr/bin/env python3
"""Timing of Python hosts on the 60 s paper scenario (improved BP, nominal plant), to show what the
host costs. Not a test: it prints a table and asserts nothing about time.

    .venv/bin/python benches/fmpy_closed_loop.py [--fmu-dir target/fmu] [--repeat 3]

Rows (wall time, best of --repeat runs; FMU unpacking and instantiation excluded where the host
allows it, see each row):
  - examples/closed_loop_fmpy.py: three FMUs wired with fmpy's FMU2Slave, h = 1 ms, 60 001
    communication points, no recording (includes unpacking the three FMUs: ~10 ms);
  - the same with the per-sample callback reading the diagnostics (what the example records);
  - QuadrotorClosedLoop with FMU2Slave: one doStep of 60 s (control_period 1 ms);
  - QuadrotorClosedLoop with FMU2Slave: 6 000 doSteps of 10 ms, reading its 39 Real outputs at
    each communication point;
  - QuadrotorClosedLoop with fmpy.simulate_fmu, output interval 10 ms (includes unpacking,
    instantiation and fmpy's recorder).
"""
from __future__ import annotations

import argparse
import importlib.util
import shutil
import sys
import time
from pathlib import Path

from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[1]


def load_example():
    spec = importlib.util.spec_from_file_location("closed_loop_fmpy", ROOT / "examples" / "closed_loop_fmpy.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def best(f, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def closed_loop_slave(fmu_path: Path):
    md = read_model_description(str(fmu_path))
    unzipdir = extract(str(fmu_path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="closed_loop")
    fmu.instantiate()
    return fmu, vr, outs, unzipdir


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu-dir", default=str(ROOT / "target" / "fmu"))
    p.add_argument("--repeat", type=int, default=3)
    a = p.parse_args(argv)
    fmu_dir = Path(a.fmu_dir)
    ex = load_example()
    rows = []

    rows.append(("fmpy FMU2Slave, 3 FMUs, h = 1 ms (examples/closed_loop_fmpy.py, no recording)",
                 best(lambda: ex.run(fmu_dir, method=3, h=1e-3, stop=60.0), a.repeat)))
    sink = []
    rows.append(("fmpy FMU2Slave, 3 FMUs, h = 1 ms, per-sample callback (diagnostics read)",
                 best(lambda: ex.run(fmu_dir, method=3, h=1e-3, stop=60.0, on_sample=lambda t, r: sink.append(r["z"])),
                      a.repeat)))

    cl_path = fmu_dir / "QuadrotorClosedLoop.fmu"
    fmu, vr, outs, unzipdir = closed_loop_slave(cl_path)
    try:
        def one_step():
            fmu.reset()
            fmu.setupExperiment(startTime=0.0, stopTime=60.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=60.0)
            return fmu.getReal([vr["z"]])

        def ten_ms():
            fmu.reset()
            fmu.setupExperiment(startTime=0.0, stopTime=60.0)
            fmu.enterInitializationMode()
            fmu.exitInitializationMode()
            for k in range(6000):
                fmu.getReal(outs)
                fmu.doStep(currentCommunicationPoint=k * 0.01, communicationStepSize=0.01)
            return fmu.getReal(outs)

        rows.append(("QuadrotorClosedLoop, FMU2Slave, one 60 s doStep", best(one_step, a.repeat)))
        rows.append(("QuadrotorClosedLoop, FMU2Slave, 6000 x 10 ms doSteps + all outputs read each", best(ten_ms, a.repeat)))
    finally:
        fmu.terminate()
        fmu.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)
    rows.append(("QuadrotorClosedLoop, fmpy.simulate_fmu, output interval 10 ms (incl. unpack)",
                 best(lambda: simulate_fmu(str(cl_path), stop_time=60.0, output_interval=0.01), a.repeat)))

    print("\n| Python host, 60 s paper scenario | wall time (best of %d) | per 1 ms control step |" % a.repeat)
    print("|---|---|---|")
    for name, t in rows:
        print(f"| {name} | {t * 1e3:.1f} ms | {t / 60_000 * 1e9:.0f} ns |")
    print()


if __name__ == "__main__":
    sys.exit(main())
