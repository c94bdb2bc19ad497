"""The SSP of the closed loop (ssp/make_ssp.py): schema-valid, complete, consistent with the
FMUs it packages, and the committed XML copy (ssp/QuadrotorClosedLoop/) is what the script
writes. The hosts that run it: test_hosts_libcosim.py, test_hosts_fmpy_ssp.py,
test_hosts_fmucontainer.py."""

from __future__ import annotations

import zipfile

import pytest
from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssd, validate_tree
from lxml import etree

import hosts_common as hc
from conftest import REPO_ROOT

ms = hc.make_ssp
COMMITTED = REPO_ROOT / "ssp" / "QuadrotorClosedLoop"
SSD_NS = {"ssd": ms.NS["ssd"], "ssc": ms.NS["ssc"], "ssv": ms.NS["ssv"], "osp": ms.NS["osp"]}


@pytest.fixture(scope="module")
def ssp(tmp_path_factory):
    return hc.ssp_file(tmp_path_factory)


def test_committed_copy_is_what_make_ssp_writes():
    """ssp/QuadrotorClosedLoop/ holds the XML of the package; regenerate it with
    `python ssp/make_ssp.py --write-text ssp/QuadrotorClosedLoop` after changing the script."""
    want = ms.text_files()
    have = {p.relative_to(COMMITTED).as_posix(): p.read_text(encoding="utf-8")
            for p in COMMITTED.rglob("*") if p.is_file()}
    assert sorted(have) == sorted(want)
    for path, text in want.items():
        assert have[path] == text, f"{path} differs from make_ssp.py's output"


def test_archive_layout(ssp):
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        assert z.testzip() is None
    assert names == set(ms.text_files()) | {f"resources/{f}.fmu" for f in ms.FMUS}


def test_every_xml_is_schema_valid(ssp):
    """Against the SSP 1.0 XSDs shipped with fmpy (SSD and SSV)."""
    with zipfile.ZipFile(ssp) as z:
        for name in z.namelist():
            if name.endswith(".ssd"):
                validate_tree(etree.fromstring(z.read(name)), "SystemStructureDescription.xsd")
            elif name.endswith(".ssv"):
                validate_tree(etree.fromstring(z.read(name)), "SystemStructureParameterValues.xsd")


def test_connections_drive_every_input_from_a_matching_output(ssp, tmp_path_factory):
    """34 connections; every input of the controller and of the plant is driven exactly once,
    by an output of the same name; every connector exists in its FMU with that causality and
    that unit."""
    fmus = hc.host_fmu_dir(tmp_path_factory)
    sources = {"trajectory": "ReferenceTrajectory", "controller": "SmcBpController", "plant": "QuadrotorPlant"}
    mds = {inst: read_model_description(str(fmus / f"{model}.fmu")) for inst, model in sources.items()}
    variables = {inst: {v.name: v for v in md.modelVariables} for inst, md in mds.items()}
    with zipfile.ZipFile(ssp) as z:
        root = etree.fromstring(z.read("SystemStructure.ssd"))
    comps = root.findall("ssd:System/ssd:Elements/ssd:Component", SSD_NS)
    assert {c.get("name"): c.get("source") for c in comps} == \
        {inst: f"resources/{model}.fmu" for inst, model in sources.items()}
    for c in comps:
        for conn in c.findall("ssd:Connectors/ssd:Connector", SSD_NS):
            v = variables[c.get("name")][conn.get("name")]
            assert conn.get("kind") == v.causality, (c.get("name"), v.name)
            real = conn.find("ssc:Real", SSD_NS)
            assert v.type == "Real" and real.get("unit") == v.unit, (c.get("name"), v.name)
    connections = [(e.get("startElement"), e.get("startConnector"), e.get("endElement"), e.get("endConnector"))
                   for e in root.findall("ssd:System/ssd:Connections/ssd:Connection", SSD_NS)]
    assert len(connections) == len(ms.REFS) + len(ms.STATES) + len(ms.U) == 34
    assert all(a == b for _, a, _, b in connections), "connections wire same-named variables"
    ends = [(e, n) for _, _, e, n in connections]
    assert len(ends) == len(set(ends)), "an input driven twice"
    # Every input the paper loop uses is driven; the controller's body rates p q r are read only
    # with rate_input = body_rates (its default reads the Euler-angle rates), the plant's rotor
    # commands w1..w4 only with actuation = rotors, and its host wind is 0 when unwired.
    unread = {"controller": {"p", "q", "r"}, "plant": {"w1", "w2", "w3", "w4", "wind_x", "wind_y", "wind_z"}}
    for inst in ("controller", "plant"):
        inputs = {n for n, v in variables[inst].items() if v.causality == "input"} - unread[inst]
        assert {n for e, n in ends if e == inst} == inputs, f"{inst} inputs left undriven"
    for s, n, _, _ in connections:
        assert variables[s][n].causality == "output"
    # fmpy's reader resolves the same system.
    ssd = read_ssd(str(ssp))
    assert [e.name for e in ssd.system.elements] == ["trajectory", "controller", "plant"]
    assert len(ssd.system.connections) == 34


@pytest.mark.parametrize("case", list(ms.CASES))
def test_variant_binds_its_plant_parameter_set(ssp, case):
    """Each variant's plant binds resources/plant_<case>.ssv, whose values are Table 1 times
    the case factors (the f64 products the Rust master uses), and the OSP step annotation and
    the experiment are there (libcosim needs the step)."""
    with zipfile.ZipFile(ssp) as z:
        root = etree.fromstring(z.read(ms.ssd_name(case)))
        plant = root.find("ssd:System/ssd:Elements/ssd:Component[@name='plant']", SSD_NS)
        bindings = plant.findall("ssd:ParameterBindings/ssd:ParameterBinding", SSD_NS)
        assert [b.get("source") for b in bindings] == [ms.ssv_name(case)]
        ssv = etree.fromstring(z.read(ms.ssv_name(case)))
    values = {p.get("name"): float(p.find("ssv:Real", SSD_NS).get("value"))
              for p in ssv.findall("ssv:Parameters/ssv:Parameter", SSD_NS)}
    fm, fxy, fz = ms.CASES[case]
    assert values == {"m": 1.1 * fm, "Ix": 1.22 * fxy, "Iy": 1.22 * fxy, "Iz": 2.2 * fz}
    if case == "heavy":
        assert values["Iz"] == 1.7600000000000002  # the f64 product, not the decimal 1.76
    other = root.findall("ssd:System/ssd:Elements/ssd:Component/ssd:ParameterBindings", SSD_NS)
    assert len(other) == 1, "only the plant binds parameters"
    ex = root.find("ssd:DefaultExperiment", SSD_NS)
    assert (float(ex.get("startTime")), float(ex.get("stopTime"))) == (0.0, 60.0)
    algo = ex.find("ssd:Annotations/ssc:Annotation[@type='com.opensimulationplatform']"
                   "/osp:Algorithm/osp:FixedStepAlgorithm", SSD_NS)
    assert float(algo.get("baseStepSize")) == 1e-3
