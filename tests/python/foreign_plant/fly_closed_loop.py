"""Fly the closed loop of examples/closed_loop_fmpy.py once and save the samples (run as a
subprocess by tests/python/test_foreign_plant.py).

    python fly_closed_loop.py OUT.npz --fmu-dir DIR [--plant-fmu PATH] [--method 3] [--step 0.001]
                              [--stop 60] [--param NAME=VALUE ...]

The controller and trajectory are always DIR/SmcBpController.fmu and DIR/ReferenceTrajectory.fmu;
the plant is DIR/QuadrotorPlant.fmu, or --plant-fmu (loaded without fmpy's model-description
validation, which pythonfmu FMUs do not pass). OUT.npz holds `columns` (names) and `data`
(one row per communication point t_k = k*h: time, the plant outputs, the reference, U1..U4)
and `plant_generation_tool` (the plant FMU's generationTool).

Why a separate process, and why it ends with os._exit: pythonfmu 0.7.0's FMU binary, loaded
into a running Python interpreter, has a use-after-free in its library destructor
(`finalizePythonInterpreter`, run at process exit after the interpreter is gone); glibc then
often aborts the process ("corrupted double-linked list", exit status 134) after everything
has run. Known upstream (NTNU-IHB/PythonFMU#228). The test process must not inherit that, so the
closed loop runs here, the results are written and flushed, and the process leaves with
os._exit, which skips the library destructors.
"""
import argparse
import importlib.util
import os
import sys
from pathlib import Path

import numpy as np
from fmpy import read_model_description

REPO_ROOT = Path(__file__).resolve().parents[3]
EXAMPLE = REPO_ROOT / "examples" / "closed_loop_fmpy.py"


def load_example():
    spec = importlib.util.spec_from_file_location("closed_loop_fmpy", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out")
    p.add_argument("--fmu-dir", required=True)
    p.add_argument("--plant-fmu", default=None)
    p.add_argument("--method", type=int, default=3)
    p.add_argument("--step", type=float, default=1e-3)
    p.add_argument("--stop", type=float, default=60.0)
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                   help="a plant parameter (repeatable)")
    a = p.parse_args(argv)

    cl = load_example()
    columns = ["time"] + cl.STATES + ["x_d", "y_d", "z_d", "psi_d"] + cl.U
    rows = []
    plant_params = {k: float(v) for k, v in (s.split("=", 1) for s in a.param)}
    extra = {} if a.plant_fmu is None else {"plant_fmu": a.plant_fmu, "validate_plant": False}
    cl.run(a.fmu_dir, a.method, a.step, a.stop, plant_params=plant_params,
           on_sample=lambda t, row: rows.append([t] + [row[c] for c in columns[1:]]), **extra)
    # Which plant actually flew (the FMU's generationTool), for the test to check.
    plant_path = a.plant_fmu or str(Path(a.fmu_dir) / "QuadrotorPlant.fmu")
    tool = read_model_description(plant_path, validate=False).generationTool
    tmp = a.out + ".part.npz"
    np.savez(tmp, columns=np.array(columns), data=np.array(rows, dtype=np.float64),
             plant_generation_tool=np.array(tool))
    os.replace(tmp, a.out)
    return 0


if __name__ == "__main__":
    try:
        rc = main()
    except BaseException:
        import traceback
        traceback.print_exc()
        rc = 1
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(rc)
