"""fmu-manipulation-toolbox 2.0's `fmucontainer` packs the closed loop into ONE FMU (an FMI 2.0
Co-Simulation "container" whose own binary loads the three FMUs and steps them), which fmpy then
validates and simulates like any FMU: 0..10 s, output_interval = step = 1 ms.

Two containers:
  * from a JSON description (hosts_common.container_description): the SSP's 34 links, the
    plant states, U1..U4 and the reference positions exposed as outputs, the plant parameters as
    start values (nominal; heavy from the heavy parameter set);
  * from ssp/QuadrotorClosedLoop.ssp itself (`fmucontainer -container X.ssp:0.001`, "alpha" in
    2.0): it takes the routing (components and connections) and nothing else: no outputs (the
    SSD has no system-level connectors), and the plant's ParameterBinding is not applied (no
    start values); its variables are recorded as the container's locals instead.

Transfer semantics, measured: the container's default PARALLEL scheduling sets every FMU's
inputs from the container's buffer, steps all, then reads all outputs: the Jacobi loop of
libcosim, with the one-sample delay, and with the embedded FMUs' time computed as k*h (a product)
whatever the host passes. fmpy_loop('jacobi') on that clock reproduces it to the last bit
(measured max |diff| 0.0, asserted <= 1e-9; on libcosim's integer-ns clock instead 2.6e-14,
which is why the clock is modelled at all). So the container differs from the Rust master exactly
as libcosim does; over the first 10 s (nominal): RMS path difference 46.6 um, max 69.4 um, RMS
tracking error 3.00x the Rust master's; see test_hosts_libcosim.py for why (ZOH lag h/2 vs 3h/2).
The `-sequential` mode would be Gauss-Seidel in configuration order; not used here.

fmpy's validate_fmu rejects the JSON container (asserted precisely, so that the test fails once
fmucontainer is fixed): its ModelStructure/InitialUnknowns lists every output, including the 12
plant states it declares initial="exact" (copied from QuadrotorPlant.fmu, whose X0 is exact),
while FMI 2.0 (section 2.2.8) admits only initial="approx"/"calculated" outputs there.
fmutool -check, the toolbox's own checker, does not test that rule and passes it. The
SSP-built container exposes no outputs and passes validate_fmu.
"""

from __future__ import annotations

import re
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

import hosts_common as hc

STOP = 10.0
N = int(round(STOP / hc.H))
REFERENCE_TOL = 1e-9
LOCALS = {**{n: f"quadrotorplant.{n}" for n in hc.STATES}, **{n: f"smcbpcontroller.{n}" for n in hc.U}}


def simulate(fmu) -> dict[str, np.ndarray]:
    md = read_model_description(str(fmu), validate=False)
    names = [v.name for v in md.modelVariables]
    ssp_built = "x" not in names
    output = list(LOCALS.values()) if ssp_built else hc.CONTAINER_OUTPUTS
    r = simulate_fmu(str(fmu), stop_time=STOP, output_interval=hc.H, step_size=hc.H, output=output,
                     validate=False)
    run = {name: np.asarray(r[name]) for name in r.dtype.names}
    if ssp_built:
        run.update({n: run[local] for n, local in LOCALS.items()})
    run["t"] = run["time"]
    return run


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return {kind: hc.once(("container-run", kind), lambda k=kind: simulate(hc.container_fmu(tmp_path_factory, k)[0]))
            for kind in ("nominal", "heavy", "ssp")}


@pytest.mark.parametrize("kind", ["nominal", "ssp"])
def test_container_passes_fmutool_check(tmp_path_factory, kind):
    fmu, log = hc.container_fmu(tmp_path_factory, kind)
    assert "Container will be built" in log or "is available" in log, log
    p = subprocess.run([hc.fmutool_bin("fmutool"), "-input", str(fmu), "-check"], stdin=subprocess.DEVNULL,
                       capture_output=True, text=True, timeout=120)
    out = p.stdout + p.stderr
    assert p.returncode == 0, out
    assert "seems to be compliant with FMI-2.0" in out and "No semantic error against the FMI-2 standard" in out, out


def test_container_initial_unknowns_rule(tmp_path_factory):
    """validate_fmu: exactly one problem, the InitialUnknowns set; what is extra is exactly the
    outputs declared initial="exact" (the plant states)."""
    fmu, _ = hc.container_fmu(tmp_path_factory, "nominal")
    problems = validate_fmu(str(fmu))
    assert len(problems) == 1, problems
    m = re.fullmatch(r"ModelStructure/InitialUnknowns does not contain the expected set of variables\. "
                     r"Expected \{(.*)\} but was \{(.*)\}\.", problems[0])
    assert m, problems[0]
    expected, actual = ({s.strip() for s in g.split(",")} for g in m.groups())
    md = read_model_description(str(fmu), validate=False)
    outputs = {v.name: v for v in md.modelVariables if v.causality == "output"}
    assert actual == set(outputs) == set(hc.CONTAINER_OUTPUTS)
    assert actual - expected == set(hc.STATES)
    assert all(outputs[n].initial == "exact" for n in hc.STATES)
    assert all(outputs[n].initial == "calculated" for n in expected)


def test_ssp_container_takes_routing_only(tmp_path_factory):
    fmu, log = hc.container_fmu(tmp_path_factory, "ssp")
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    assert not [v for v in md.modelVariables if v.causality in ("input", "output", "parameter")]
    assert "Auto-wiring: 0 parameters, 0 inputs, 0 outputs, 0 links." in log
    assert "ALPHA" in log
    # The 34 links of the SSD are there (as locals routed between the embedded FMUs), start
    # values are not: the plant's ParameterBinding (resources/plant_nominal.ssv: m, Ix, Iy, Iz)
    # is ignored, where the JSON description's "start" entries do arrive.
    assert len([v for v in md.modelVariables if v.causality == "local"]) == 34
    assert plant_real_start_values(fmu) == {}
    heavy, _ = hc.container_fmu(tmp_path_factory, "heavy")
    vr = {v.name: v.valueReference for v in read_model_description(
        str(hc.host_fmu_dir(tmp_path_factory) / "QuadrotorPlant.fmu")).modelVariables}
    assert plant_real_start_values(heavy) == {vr[k]: v for k, v in hc.make_ssp.plant_params("heavy").items()}


def plant_real_start_values(fmu) -> dict[int, float]:
    """The start values the container sets on its embedded QuadrotorPlant.fmu (Real), by value
    reference, from its resources/container.txt."""
    with zipfile.ZipFile(fmu) as z:
        lines = z.read("resources/container.txt").decode().splitlines()
    i = lines.index("# Start values of QuadrotorPlant.fmu - real64: <FMU_VR> <DIM> <RESET> <VALUE>")
    count = int(lines[i + 1].split()[0])
    out = {}
    for line in lines[i + 2: i + 2 + count]:
        vr, dim, _reset, value = line.split()
        assert dim == "1"
        out[int(vr)] = float(value)
    return out


@pytest.mark.parametrize("kind", ["nominal", "heavy", "ssp"])
def test_container_is_the_jacobi_loop(runs, tmp_path_factory, kind):
    run = runs[kind]
    assert len(run["t"]) == N + 1
    np.testing.assert_allclose(run["t"], np.arange(N + 1) * hc.H, rtol=0, atol=1e-12)
    case = "heavy" if kind == "heavy" else "nominal"
    ref = hc.reference(tmp_path_factory, "jacobi", case, N, grid="product")
    worst = hc.max_abs(run, ref, hc.STATES + hc.U)
    print(f"\n[{kind}] container vs fmpy Jacobi reference (k*h clock): max |diff| = {worst:.3g}")
    assert worst <= REFERENCE_TOL


def test_container_vs_rust_master(runs, tmp_path_factory):
    out = {}
    for kind in ("nominal", "heavy"):
        rust = hc.rust_master(tmp_path_factory, kind)
        rust10 = {k: v[: N + 1] for k, v in rust.items()}
        run = runs[kind]
        out[kind] = (hc.rms_position_difference(run, rust10), hc.max_abs(run, rust10, hc.POS),
                     hc.rms_tracking_error(run) / hc.rms_tracking_error(rust10))
        print(f"\n[{kind}] container vs Rust master, 0..10 s: RMS path difference {out[kind][0]:.4g} m, "
              f"max {out[kind][1]:.4g} m, tracking error ratio {out[kind][2]:.4f}")
    rms, worst, ratio = out["nominal"]
    assert rms == pytest.approx(4.655e-5, rel=0.05)
    assert worst == pytest.approx(6.936e-5, rel=0.05)
    assert ratio == pytest.approx(3.0, rel=0.025)
    rms, worst, _ = out["heavy"]
    assert rms == pytest.approx(3.761e-4, rel=0.05)
    assert worst == pytest.approx(1.393e-3, rel=0.05)
