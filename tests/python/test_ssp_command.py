"""`quadrotor-fmu ssp --plant PATH.fmu --map MAP.toml --out system.ssp`: the system of `fly` as an
SSP 1.0 package.

* Structure: the SSD parses; every connection's endpoints are connectors of its components and,
  in the FMU the package embeds, an output and an input of those names; a connection with a
  scale or an offset carries ssc:LinearTransformation with the map's numbers; the map's
  parameters are in the component's .ssv, which its ParameterBinding names; the OSP step
  annotation is there (libcosim needs it). Checked on the C plant (tests/foreign_plant_c) with a
  map full of sign flips, and on our own plant with the identity map.
* libcosim runs the identity-map package of our own plant (examples/maps/own_plant.toml) as it
  runs ssp/make_ssp.py's package: the same samples (asserted <= 1e-9; measured 0.0), i.e. the
  Jacobi loop of docs/hosts.md, with the tracking error ratio libcosim / Rust master = 3
  (+-2.5 %, the prediction of docs/hosts.md).

Runtime: about 20 s alone (two 60 s libcosim runs and one 60 s Rust master run), about 10 s in
the whole suite, where test_hosts_libcosim.py shares the project package's run.
"""

from __future__ import annotations

import subprocess
import zipfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

import hosts_common as hc
from conftest import REPO_ROOT

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations"}
OWN_MAP = REPO_ROOT / "examples" / "maps" / "own_plant.toml"

# A wiring of the C plant to today's controller (z_up, Euler rates, U1..U4) that exercises every
# kind of entry; it is not meant to fly (w1..w4 from U1..U4 is not a mixer).
SIGN_FLIP_MAP = """
description = "ForeignQuadX, structure test"
by_name = ["trajectory -> controller"]
[inputs]
controller.x = "plant.x"
controller.y = { from = "plant.y", scale = -1.0 }
controller.z = { from = "plant.z", scale = -1.0, offset = 0.25 }
controller.phi = "plant.roll"
controller.theta = { from = "plant.pitch", scale = -1.0 }
controller.psi = { from = "plant.yaw", scale = -1.0 }
controller.x_dot = "plant.vx"
controller.y_dot = { from = "plant.vy", scale = -1.0 }
controller.z_dot = { from = "plant.vz", scale = -1.0 }
controller.phi_dot = "plant.roll_rate"
controller.theta_dot = { from = "plant.pitch_rate", scale = -1.0 }
controller.psi_dot = "default"
plant.w1 = { from = "controller.U1", scale = 50.0 }
plant.w2 = { from = "controller.U1", scale = 50.0 }
plant.w3 = { from = "controller.U1", scale = 50.0 }
plant.w4 = 400.0
[parameters]
plant.mass = 1.1
plant.tau_motor = 0.02
controller.g = 9.80665
"""


def ssp_command(plant: Path, map_path: Path, out: Path, fmu_dir: Path) -> Path:
    cmd = hc.rust_master_command() + ["ssp", "--plant", str(plant), "--map", str(map_path), "--out", str(out),
                                      "--fmu-dir", str(fmu_dir)]
    p = subprocess.run(cmd, cwd=REPO_ROOT, stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, f"{' '.join(cmd)}:\n{p.stdout}\n{p.stderr}"
    assert out.is_file()
    return out


def check_structure(ssp: Path, tmp: Path) -> dict:
    """Every structural property of the module doc; returns what was found."""
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        z.extractall(tmp)
    system = root.find("ssd:System", NS)
    comps = {c.get("name"): c for c in system.find("ssd:Elements", NS)}
    assert sorted(comps) == ["controller", "plant", "trajectory"]
    mds, connectors, ssv = {}, {}, {}
    for name, c in comps.items():
        assert c.get("source") in names, c.get("source")
        mds[name] = {v.name: v for v in read_model_description(str(tmp / c.get("source"))).modelVariables}
        connectors[name] = {k.get("name"): k.get("kind") for k in c.find("ssd:Connectors", NS)}
        for n, kind in connectors[name].items():
            assert mds[name][n].causality == kind, (name, n)
        b = c.find("ssd:ParameterBindings/ssd:ParameterBinding", NS)
        if b is not None:
            assert b.get("source") in names
            ps = ET.fromstring((tmp / b.get("source")).read_text())
            ssv[name] = {p.get("name"): p[0] for p in ps.find("ssv:Parameters", NS)}
            for n in ssv[name]:
                assert n in mds[name], (name, n)
    conns = []
    for e in system.find("ssd:Connections", NS):
        a, ac, b, bc = (e.get(k) for k in ("startElement", "startConnector", "endElement", "endConnector"))
        assert connectors[a].get(ac) == "output", (a, ac)
        assert connectors[b].get(bc) == "input", (b, bc)
        lt = e.find("ssc:LinearTransformation", NS)
        conns.append((a, ac, b, bc, None if lt is None else (float(lt.get("factor")), float(lt.get("offset")))))
    step = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
    assert step is not None and float(step.get("baseStepSize")) == hc.H
    return {"connections": conns, "ssv": ssv, "connectors": connectors, "mds": mds}


def test_ssp_of_the_c_plant_is_structurally_sound(foreign_plant_fmu, tmp_path):
    map_path = tmp_path / "flip.toml"
    map_path.write_text(SIGN_FLIP_MAP)
    before = foreign_plant_fmu.read_bytes()
    ssp = ssp_command(foreign_plant_fmu, map_path, tmp_path / "out" / "system.ssp", REPO_ROOT / "target" / "fmu")
    assert foreign_plant_fmu.read_bytes() == before
    found = check_structure(ssp, tmp_path / "x")
    conns = {(a, ac, b, bc): lt for a, ac, b, bc, lt in found["connections"]}
    assert conns[("plant", "z", "controller", "z")] == (-1.0, 0.25)
    assert conns[("plant", "y", "controller", "y")] == (-1.0, 0.0)
    assert conns[("plant", "x", "controller", "x")] is None
    assert conns[("controller", "U1", "plant", "w3")] == (50.0, 0.0)
    assert ("trajectory", "x_d_ddddot", "controller", "x_d_ddddot") in conns
    assert len(conns) == 18 + 11 + 3
    assert "psi_dot" not in found["connectors"]["controller"]  # "default": not connected
    ssv = found["ssv"]
    assert float(ssv["plant"]["mass"].get("value")) == 1.1
    assert float(ssv["plant"]["w4"].get("value")) == 400.0  # a held input, bound as its start
    assert float(ssv["controller"]["g"].get("value")) == 9.80665
    assert "trajectory" not in ssv
    with zipfile.ZipFile(ssp) as z:
        assert z.read("resources/ForeignQuadX.fmu") == before


@pytest.fixture(scope="module")
def own_ssp(tmp_path_factory):
    fmu_dir = hc.host_fmu_dir(tmp_path_factory)
    out = hc.work_dir(tmp_path_factory) / "ssp-command" / "own_plant.ssp"
    return ssp_command(fmu_dir / "QuadrotorPlant.fmu", OWN_MAP, out, fmu_dir)


def test_ssp_of_our_plant_with_the_identity_map(own_ssp, tmp_path):
    found = check_structure(own_ssp, tmp_path)
    mds = found["mds"]

    def same_named(a, b):
        return {(a, n, b, n) for n, v in mds[a].items()
                if v.causality == "output" and n in mds[b] and mds[b][n].causality == "input"}

    # The paper loop's 34, and the same-named pairs that only options read: the plant's body
    # rates p q r (rate_input = body_rates), the controller's rotor commands w1..w4 (actuation =
    # rotors).
    wanted = same_named("trajectory", "controller") | same_named("plant", "controller") | same_named("controller", "plant")
    assert {("plant", "p", "controller", "p"), ("controller", "w1", "plant", "w1")} <= wanted
    assert {c[:4] for c in found["connections"]} == wanted and len(found["connections"]) == len(wanted)
    assert len(wanted) == 34 + 3 + 4
    assert all(lt is None for *_, lt in found["connections"])
    assert found["ssv"] == {}


def test_libcosim_runs_it_as_the_project_ssp_and_the_jacobi_prediction_holds(own_ssp, tmp_path_factory):
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    log_output_level(CosimLogLevel.ERROR)
    ours = hc.once(("libcosim", "ssp-command", "own_plant"), lambda: hc.libcosim_run(own_ssp, 60.0))
    project = hc.once(("libcosim", "nominal", hc.H_NS), lambda: hc.libcosim_run(hc.ssp_file(tmp_path_factory), 60.0))
    worst = hc.max_abs(ours, project, hc.STATES + hc.U)
    rust = hc.rust_master(tmp_path_factory, "nominal")
    e_rust, e_lc = hc.rms_tracking_error(rust), hc.rms_tracking_error(ours)
    print(f"\nlibcosim, `ssp` package vs ssp/make_ssp.py package: max |diff| {worst:.3g}; "
          f"RMS tracking error libcosim {e_lc:.5g} m / Rust master {e_rust:.5g} m = {e_lc / e_rust:.4f}")
    assert worst <= 1e-9
    assert e_lc / e_rust == pytest.approx(3.0, rel=0.025)
    assert np.all(ours["m"] == 1.1)
