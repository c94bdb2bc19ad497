"""Fixtures of the FMU test suite: where the packaged FMUs are, their model descriptions, and
one extracted copy of each per test session.

The FMUs are built by `cargo run --release -- package` into target/fmu/ (scripts/test.sh does
that first). Set QUADROTOR_FMU_DIR to test FMUs from another folder.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from fmpy import extract, read_model_description

REPO_ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = Path(os.environ.get("QUADROTOR_FMU_DIR", REPO_ROOT / "target" / "fmu")).resolve()
PLANT_FMU = FMU_DIR / "QuadrotorPlant.fmu"

HOW_TO_BUILD = (
    "build the FMUs first: `cargo build --release && cargo run --release -- package` "
    "(or run the whole suite with `bash scripts/test.sh`)"
)


def require_fmu(path: Path) -> Path:
    if not path.is_file():
        pytest.fail(f"{path} not found: {HOW_TO_BUILD}", pytrace=False)
    return path


def packaged_fmus() -> list[Path]:
    """Every .fmu in FMU_DIR (the plant's path even when absent, so that its test fails)."""
    found = sorted(FMU_DIR.glob("*.fmu"))
    return found if PLANT_FMU in found else [PLANT_FMU, *found]


def pytest_generate_tests(metafunc):
    # `any_fmu`: one test per packaged FMU.
    if "any_fmu" in metafunc.fixturenames:
        fmus = packaged_fmus()
        metafunc.parametrize("any_fmu", fmus, ids=[p.stem for p in fmus])


@pytest.fixture
def any_fmu(request) -> Path:  # parametrized by pytest_generate_tests
    return require_fmu(request.param)


@pytest.fixture(scope="session")
def plant_fmu() -> Path:
    return require_fmu(PLANT_FMU)


@pytest.fixture(scope="session")
def plant_md(plant_fmu):
    return read_model_description(str(plant_fmu), validate=False)


@pytest.fixture(scope="session")
def plant_unzipdir(plant_fmu, tmp_path_factory) -> str:
    return extract(str(plant_fmu), unzipdir=str(tmp_path_factory.mktemp("QuadrotorPlant")))


@pytest.fixture(scope="session")
def plant_params(plant_md) -> dict[str, float]:
    """The plant's numeric parameter start values (Real, Integer, Enumeration), from its
    modelDescription."""
    return {
        v.name: float(v.start)
        for v in plant_md.modelVariables
        if v.causality == "parameter" and v.type != "Boolean"
    }


@pytest.fixture(scope="session")
def foreign_plant_fmu(tmp_path_factory) -> Path:
    """ForeignQuadX.fmu (tests/foreign_plant_c/), compiled with cc and zipped for this session."""
    from foreign_plant_c import build_foreign_plant

    return build_foreign_plant(tmp_path_factory.mktemp("foreign_plant_c"))
