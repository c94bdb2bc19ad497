"""The Monte Carlo study (python/quadrotor_fmu/montecarlo.py) on QuadrotorClosedLoop.fmu:

- a small study (6 sampled plants x 2 methods, 10 s) on an embedded 2-worker dask LocalCluster
  equals the serial run (same function, no dask) exactly, bit for bit, and so does the same study
  sent to an existing cluster through its scheduler address;
- same seed -> identical study; another seed -> other samples; run i's sample does not depend on
  the number of runs;
- a 3x heavier plant is a failure (max |e_z| > 0.5 m), a diverging one (FMU error) too, neither
  crashes the study, on dask as serially, and the summary's failure rate counts them;
- the per-run metrics equal those computed from fmpy's own simulate_fmu of the same plant;
- the command line writes the table (exact doubles), the summaries and the figures.

Everything runs on this machine (LocalCluster on the loopback, no network); about 15 s.
"""

from __future__ import annotations

import json
import math
import struct
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import FMU_DIR, REPO_ROOT, require_fmu

sys.path.insert(0, str(REPO_ROOT / "python"))
from quadrotor_fmu import montecarlo as mc  # noqa: E402

CLOSED_LOOP_FMU = FMU_DIR / "QuadrotorClosedLoop.fmu"
SMALL = dict(runs=6, mass_spread=0.2, inertia_spread=0.2, methods=(2, 3), seed=1, duration=10.0,
             output_interval=0.01)


def exact(rows):
    """Rows as tuples with every float as its bit pattern (NaN-safe, exact)."""
    return [tuple(struct.pack("<d", v).hex() if isinstance(v, float) else v for v in (r[c] for c in mc.COLUMNS))
            for r in rows]


@pytest.fixture(scope="module")
def config() -> mc.StudyConfig:
    return mc.StudyConfig(fmu=str(require_fmu(CLOSED_LOOP_FMU)), **SMALL)


@pytest.fixture(scope="module")
def serial(config) -> mc.StudyResult:
    return mc.run_study(config, serial=True)


@pytest.fixture(scope="module")
def cluster():
    """An 'existing' cluster: 2 worker processes on the loopback."""
    from dask.distributed import LocalCluster

    c = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                     host="127.0.0.1")
    yield c
    c.close()


ABSURD = [mc.Sample(0, 1.0, 1.0, 1.0),     # the nominal plant
          mc.Sample(1, 3.0, 1.0, 1.0),     # 3x heavier: falls, max |e_z| >> 0.5 m
          mc.Sample(2, 1e-3, 1.0, 1.0)]    # 1000x lighter: leaves the 10 km box, the FMU refuses the step


def test_serial_study_is_sane(config, serial):
    rows = serial.rows
    assert [(r["run"], r["method"]) for r in rows] == [(i, m) for i in range(6) for m in (2, 3)]
    assert all(r["status"] == "ok" for r in rows)
    for r in rows:
        assert r["n_recorded"] == 1001 and r["n_samples"] == 10_001 and r["t_end"] == 10.0
        assert r["m"] == 1.1 * r["mass_factor"] and r["Ix"] == r["Iy"] == 1.22 * r["ixy_factor"]
        # RMS over the 10 ms samples vs the exact one over every 1 ms control period
        assert r["rms_ez"] == pytest.approx(r["rms_ez_ise"], rel=0.02)
        assert r["failed"] == int(r["max_abs_ez"] > 0.5)
    assert len({r["rms_ez"] for r in rows}) == len(rows)  # the samples matter


def test_local_cluster_equals_serial_exactly(config, serial):
    seen = []
    dask = mc.run_study(config, workers=2, on_row=seen.append)
    assert dask.executor.startswith("dask LocalCluster(2 workers")
    assert len(seen) == 12
    assert exact(dask.rows) == exact(serial.rows)


def test_existing_scheduler_equals_serial_exactly(config, serial, cluster):
    res = mc.run_study(config, scheduler=cluster.scheduler_address)
    assert res.executor == f"dask {cluster.scheduler_address}"
    assert exact(res.rows) == exact(serial.rows)
    # each worker process that ran tasks extracted the FMU once (cached by its SHA-256), in its own folder
    from dask.distributed import Client

    with Client(cluster) as client:
        caches = client.run(mc.cached_fmus)
    used = [c for c in caches.values() if c]
    assert used and all(list(c) == [res.fmu_sha256] for c in used)
    assert len({c[res.fmu_sha256] for c in used}) == len(used)
    print(f"\n{len(used)} of {len(caches)} workers ran tasks")


def test_same_seed_identical_other_seed_different(config, serial):
    again = mc.run_study(config, serial=True)
    assert exact(again.rows) == exact(serial.rows)
    a = mc.sample_runs(6, 0.2, 0.2, seed=1)
    assert a == mc.sample_runs(6, 0.2, 0.2, seed=1)
    b = mc.sample_runs(6, 0.2, 0.2, seed=2)
    assert all(x.mass_factor != y.mass_factor and x.ixy_factor != y.ixy_factor for x, y in zip(a, b))
    assert mc.sample_runs(3, 0.2, 0.2, seed=1) == a[:3]  # run i's sample does not depend on the count
    assert [s.mass_factor for s in a] == [r["mass_factor"] for r in serial.rows[::2]]


def test_sampling_distribution():
    s = mc.sample_runs(4000, 0.2, 0.1, seed=7)
    for name, spread in (("mass_factor", 0.2), ("ixy_factor", 0.1), ("iz_factor", 0.1)):
        v = np.array([getattr(x, name) for x in s])
        assert v.min() >= 1 - spread and v.max() <= 1 + spread
        assert abs(v.mean() - 1) < 0.01 and abs(v.std() - spread / math.sqrt(3)) < 0.01 * spread * 10
    f = np.array([[x.mass_factor, x.ixy_factor, x.iz_factor] for x in s])
    assert np.all(np.abs(np.corrcoef(f.T) - np.eye(3)) < 0.06)  # independent
    first = np.random.Generator(np.random.PCG64(np.random.SeedSequence(7).spawn(1)[0])).uniform(0.8, 1.2)
    assert s[0].mass_factor == first  # the documented derivation


def check_absurd(rows, summary):
    by = {(r["run"], r["method"]): r for r in rows}
    for m in (2, 3):
        assert by[0, m]["failed"] == 0 and by[0, m]["status"] == "ok"
        heavy = by[1, m]
        assert heavy["status"] == "ok" and heavy["failed"] == 1 and heavy["failure_reason"] == "max_abs_ez>0.5"
        assert heavy["max_abs_ez"] > 3 and heavy["min_z"] < -3  # it fell
        light = by[2, m]
        assert light["status"] == "fmu_error" and light["failed"] == 1
        assert "fmi2DoStep" in light["error"] and "10000 m" in light["error"]
        assert 0 < light["t_end"] < 1 and light["n_recorded"] == round(light["t_end"] / 0.01) + 1
    for name in ("standard_bp", "improved_bp"):
        e = summary[name]
        assert (e["runs"], e["failures"], e["fmu_errors"], e["ez_failures"], e["completed"]) == (3, 2, 1, 1, 2)
        assert e["failure_rate"] == 2 / 3
        assert e["metrics"]["rms_ez"]["n"] == 2  # statistics over the completed runs


def test_absurd_plants_are_failures_not_crashes(config, cluster):
    serial = mc.run_study(config, serial=True, samples=ABSURD)
    check_absurd(serial.rows, mc.summarize(serial.rows, config.methods))
    dask = mc.run_study(config, scheduler=cluster.scheduler_address, samples=ABSURD)
    check_absurd(dask.rows, mc.summarize(dask.rows, config.methods))
    assert exact(dask.rows) == exact(serial.rows)


def test_metrics_equal_fmpy_simulate_fmu(config):
    sample = mc.Sample(0, 1.13, 0.9, 1.1)
    row = mc.simulate_run(mc.FmuBlob.from_path(config.fmu), sample, 3, 10.0, 0.01)
    res = simulate_fmu(config.fmu, stop_time=10.0, output_interval=0.01,
                       start_values={"m": 1.1 * 1.13, "Ix": 1.22 * 0.9, "Iy": 1.22 * 0.9, "Iz": 2.2 * 1.1,
                                     "method": 3})
    assert len(res) == row["n_recorded"] == 1001
    for a in "xyz":
        e = res[f"{a}_d"] - res[a]
        assert row[f"rms_e{a}"] == float(np.sqrt(np.mean(e * e)))
        assert row[f"max_abs_e{a}"] == float(np.max(np.abs(e)))
        assert row[f"ise_{a}"] == res[f"ise_{a}"][-1]
    assert row["min_z"] == res["z"].min()
    for i in range(1, 5):
        assert row[f"tv_U{i}"] == res[f"tv_U{i}"][-1]
        assert row[f"tv_U{i}_per_s"] == res[f"tv_U{i}"][-1] / 10.0
    for g in ("c_z", "eps_z", "c_psi", "eps_psi"):
        assert row[g] == res[g][-1]
    assert row["n_samples"] == res["n_samples"][-1] == 10_001


def test_summary_statistics():
    rows = []
    for i, v in enumerate([1.0, 2.0, 3.0, 4.0, 100.0]):
        r = mc._row_base(mc.Sample(i, 1.0, 1.0, 1.0), 3)
        r.update({k: v for k in mc.SUMMARY_METRICS})
        rows.append(r)
    rows[4].update(status="fmu_error", failed=1, failure_reason="fmu_error")
    rows[3].update(failed=1, failure_reason="max_abs_ez>0.5")
    st = mc.summarize(rows, (3,))["improved_bp"]
    assert (st["runs"], st["completed"], st["failures"], st["failure_rate"]) == (5, 4, 2, 0.4)
    rz = st["metrics"]["rms_ez"]
    assert rz["n"] == 4 and rz["mean"] == 2.5 and rz["std"] == pytest.approx(np.std([1, 2, 3, 4], ddof=1))
    assert (rz["p5"], rz["p50"], rz["p95"]) == tuple(np.percentile([1, 2, 3, 4], [5, 50, 95]))


def test_command_line_writes_outputs(config, tmp_path):
    out = tmp_path / "mc"
    rc = mc.main(["--runs", "4", "--methods", "two_smc,improved_bp", "--serial", "--duration", "2",
                  "--seed", "3", "--fmu", config.fmu, "--out", str(out), "--quiet"])
    assert rc == 0
    rows = mc.read_runs_csv(out / "runs.csv")
    cfg = mc.StudyConfig(runs=4, methods=(1, 3), seed=3, duration=2.0, fmu=config.fmu)
    assert exact(rows) == exact(mc.run_study(cfg, serial=True).rows)  # the CSV holds the exact doubles
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary) == {"two_smc", "improved_bp"} and summary["improved_bp"]["runs"] == 4
    study = json.loads((out / "study.json").read_text())
    assert study["config"]["seed"] == 3 and len(study["fmu_sha256"]) == 64
    assert "| improved_bp | rms_ez |" in (out / "summary.md").read_text()
    assert (out / "summary.csv").read_text().startswith("method,runs,failures,failure_rate")
    figures = sorted(p.name for p in out.iterdir() if p.suffix in (".png", ".svg"))
    assert [f.rsplit(".", 1)[0] for f in figures] == ["distributions", "error_vs_mass"]
    for f in figures:
        if f.endswith(".svg"):
            root = ET.parse(out / f).getroot()
            assert root.tag == "{http://www.w3.org/2000/svg}svg" and len(root) > 20
        else:
            assert (out / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_command_line_rejects_bad_arguments(config, capsys):
    assert mc.main(["--methods", "pid", "--fmu", config.fmu]) == 2
    assert mc.main(["--mass-spread", "1.5", "--fmu", config.fmu]) == 2
    assert mc.main(["--duration", "1.005", "--output-interval", "0.01", "--fmu", config.fmu]) == 2
    assert mc.main(["--fmu", "/nonexistent.fmu"]) == 2
    assert capsys.readouterr().err.count("error:") == 4


def test_python_dash_m_on_an_embedded_cluster(config, tmp_path):
    """The documented entry point: PYTHONPATH=python python -m quadrotor_fmu.montecarlo (dask spawns its
    worker processes from it, which must find the task function by its module name)."""
    import os
    import subprocess

    env = {**os.environ, "PYTHONPATH": str(REPO_ROOT / "python")}
    out = tmp_path / "cli"
    p = subprocess.run([sys.executable, "-m", "quadrotor_fmu.montecarlo", "--runs", "3", "--methods", "improved_bp",
                        "--workers", "1", "--duration", "1", "--fmu", config.fmu, "--out", str(out)],
                       env=env, cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert "on dask LocalCluster(1 worker x 1 thread)" in p.stdout
    assert "3/3" in p.stderr  # the progress line (ours, or tqdm when installed)
    cfg = mc.StudyConfig(runs=3, methods=(3,), duration=1.0, fmu=config.fmu)
    assert exact(mc.read_runs_csv(out / "runs.csv")) == exact(mc.run_study(cfg, serial=True).rows)
    p = subprocess.run([sys.executable, "-m", "quadrotor_fmu", "montecarlo", "--help"], env=env,
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "--scheduler" in p.stdout
