"""Static checks of every packaged FMU: fmpy's validator, fmu-manipulation-toolbox's `-check`,
and the archive layout. The last tests break a copy of the FMU on purpose, to show that the
checks used here do fail on a non-compliant FMU (and so mean something when they pass)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from conftest import FMU_DIR, HOW_TO_BUILD, PLANT_FMU


def fmutool_exe() -> str:
    exe = Path(sys.executable).with_name("fmutool")
    if exe.exists():
        return str(exe)
    found = shutil.which("fmutool")
    if not found:
        pytest.fail("fmutool (fmu-manipulation-toolbox) is not installed: run scripts/setup.sh", pytrace=False)
    return found


def fmutool_check(fmu: Path) -> tuple[int, str]:
    p = subprocess.run(
        [fmutool_exe(), "-input", str(fmu), "-check"],
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        timeout=120,
    )
    return p.returncode, p.stdout


def assert_fmutool_compliant(fmu: Path):
    rc, out = fmutool_check(fmu)
    errors = [line for line in out.splitlines() if line.startswith("ERROR")]
    assert rc == 0, f"fmutool -check exited {rc}:\n{out}"
    assert not errors, "fmutool -check reported errors:\n" + "\n".join(errors)
    # Both stages must have run and passed (the conformity check against the XSD, then the
    # semantic checks), not merely printed nothing.
    assert "seems to be compliant with FMI-2.0" in out, out
    assert "No semantic error against the FMI-2 standard" in out, out


def test_plant_fmu_is_packaged():
    assert PLANT_FMU.is_file(), f"{PLANT_FMU} not found in {FMU_DIR}: {HOW_TO_BUILD}"


def test_fmpy_validate_fmu(any_fmu):
    assert validate_fmu(str(any_fmu)) == []


def test_fmutool_check(any_fmu):
    assert_fmutool_compliant(any_fmu)


def test_archive_layout(any_fmu):
    md = read_model_description(str(any_fmu))
    with zipfile.ZipFile(any_fmu) as z:
        names = set(z.namelist())
        assert z.testzip() is None
    assert md.fmiVersion == "2.0"
    assert md.coSimulation is not None and md.modelExchange is None
    assert md.modelName == any_fmu.stem
    assert "modelDescription.xml" in names
    assert f"binaries/linux64/{md.coSimulation.modelIdentifier}.so" in names
    assert "documentation/index.html" in names
    vrs = [(v.type, v.valueReference) for v in md.modelVariables]
    assert len(vrs) == len(set(vrs)), "duplicate value references"
    names_ = [v.name for v in md.modelVariables]
    assert len(names_) == len(set(names_)), "duplicate variable names"


def test_plant_interface(plant_md):
    """The plant's public interface: 12 state outputs first, inputs U1..U4 first, fixed
    parameters; then the options of docs/plant-options.md (test_plant_options.py)."""
    by_causality: dict[str, list[str]] = {}
    for v in plant_md.modelVariables:
        assert v.type == "Real" or v.causality == "parameter", v.name
        by_causality.setdefault(v.causality, []).append(v.name)
    assert by_causality["output"][:12] == [
        "x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot",
    ]
    assert by_causality["input"] == ["U1", "U2", "U3", "U4", "w1", "w2", "w3", "w4", "wind_x", "wind_y", "wind_z"]
    assert {"m", "l", "Ix", "Iy", "Iz", "g", "d", "max_step"} <= set(by_causality["parameter"])
    cs = plant_md.coSimulation
    assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate
    assert not cs.canBeInstantiatedOnlyOncePerProcess


# --- the checks themselves must be able to fail ------------------------------------------------

BREAKAGES = {
    "bogus-causality": ('causality="output"', 'causality="bogus"'),
    "output-missing-from-ModelStructure": (None, "drop-first-output-unknown"),
    "input-without-start": ('<Real unit="N" start="0"/>', '<Real unit="N"/>'),
}


def broken_copy(src: Path, kind: str, tmp_path: Path) -> Path:
    old, new = BREAKAGES[kind]
    with zipfile.ZipFile(src) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    xml = entries["modelDescription.xml"].decode("utf-8")
    if old is None:
        start = xml.index("<Outputs>")
        first = xml.index("<Unknown ", start)
        end = xml.index("/>", first) + 2
        xml = xml[:first] + xml[end:]
    else:
        assert old in xml, f"{old!r} not in the modelDescription: update BREAKAGES"
        xml = xml.replace(old, new, 1)
    entries["modelDescription.xml"] = xml.encode("utf-8")
    out = tmp_path / src.name
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for n, data in entries.items():
            z.writestr(n, data)
    return out


@pytest.mark.parametrize("kind", sorted(BREAKAGES))
def test_checks_reject_broken_fmu(plant_fmu, tmp_path, kind):
    bad = broken_copy(plant_fmu, kind, tmp_path)
    assert validate_fmu(str(bad)) != []
    with pytest.raises(AssertionError):
        assert_fmutool_compliant(bad)
    rc, _ = fmutool_check(bad)
    assert rc != 0


def test_unchanged_copy_passes_the_checks(plant_fmu, tmp_path):
    """The re-zipping of broken_copy is not what the checks react to."""
    out = tmp_path / plant_fmu.name
    with zipfile.ZipFile(plant_fmu) as zin, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as zout:
        for n in zin.namelist():
            zout.writestr(n, zin.read(n))
    assert validate_fmu(str(out)) == []
    assert_fmutool_compliant(out)
