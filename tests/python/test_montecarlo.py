"""The Monte Carlo study (python/quadrotor_fmu/montecarlo.py) on QuadrotorClosedLoop.fmu:

- a small study (6 sampled plants x 2 methods, 10 s) on an embedded 2-worker dask LocalCluster
  equals the serial run (same function, no dask) exactly, bit for bit, and so does the same study
  sent to an existing cluster through its scheduler address;
- same seed -> identical study; another seed -> other samples; run i's sample does not depend on
  the number of runs;
- a 3x heavier plant is a failure (max |e_z| > 0.5 m), a diverging one (FMU error) too, neither
  crashes the study, on dask as serially, and the summary's failure rate counts them;
- the FMU's running extremes (max_abs_e*, min_z) equal a recomputation from a trace stepped at the
  control period, at every sample, and survive an FMU state restore;
- the per-run metrics, taken from the FMU's running metrics at 1 s communication steps, equal those
  recomputed from fmpy's own simulate_fmu of the same plant at the control period, and do not
  depend on the communication step (1 s, 10 ms, 1 ms give the same doubles);
- --factor samples any FMU parameter: reproducible, different across seeds, the mass/inertia
  draws unchanged, the value reaching the FMU; an unknown name, a wrong type or an out-of-range
  value is refused with a message naming the factor, before any run;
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
             output_interval=1.0)
PERIOD = 0.001  # the FMU's control_period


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
        assert r["n_steps"] == 10 and r["n_samples"] == 10_001 and r["t_end"] == 10.0
        assert r["m"] == 1.1 * r["mass_factor"] and r["Ix"] == r["Iy"] == 1.22 * r["ixy_factor"]
        # both names hold the exact RMS over every 1 ms control period, from the FMU's ISE
        for a in "xyz":
            assert r[f"rms_e{a}"] == r[f"rms_e{a}_ise"] == math.sqrt(r[f"ise_{a}"] / (10_001 * PERIOD))
            assert 0 < r[f"max_abs_e{a}"] < 1
        assert r["min_z"] <= 0  # it starts at z = 0
        assert r["failed"] == int(r["max_abs_ez"] > 0.5)
    assert len({r["rms_ez"] for r in rows}) == len(rows)  # the samples matter


def test_local_cluster_equals_serial_exactly(config, serial):
    seen = []
    dask = mc.run_study(config, workers=2, on_row=seen.append)
    assert dask.executor.startswith("dask LocalCluster(2 workers")
    assert len(seen) == 12
    assert exact(dask.rows) == exact(serial.rows)


def test_existing_scheduler_equals_serial_exactly(config, serial, cluster):
    res = mc.run_study(config, scheduler=cluster.scheduler_address, batch=5)  # batches of 5, 5 and 2 runs
    assert res.executor == f"dask {cluster.scheduler_address}"
    assert exact(res.rows) == exact(serial.rows)
    assert 0 < res.task_cpu_s <= res.task_wall_s * 1.05  # the tasks' own time, summed (study.json)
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
        # stepped on at the control period from the last good 1 s point: t_end is the last good sample
        assert 0 < light["t_end"] < 1 and light["n_samples"] == round(light["t_end"] / PERIOD) + 1
        assert light["n_steps"] == light["n_samples"] - 1  # every step after t = 0 was one control period
        assert light["max_abs_ez"] > 100 and light["min_z"] < -100  # up to the last good sample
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


def trace_at_control_period(fmu, start_values, stop_time):
    """fmpy's simulate_fmu with the control period as the output interval: every sample."""
    return simulate_fmu(fmu, stop_time=stop_time, output_interval=PERIOD, start_values=start_values,
                        output=["x", "y", "z", "x_d", "y_d", "z_d", "ise_x", "ise_y", "ise_z", "tv_U1", "tv_U2",
                                "tv_U3", "tv_U4", "c_z", "eps_z", "c_psi", "eps_psi", "n_samples",
                                "max_abs_ex", "max_abs_ey", "max_abs_ez", "min_z"])


def test_running_extremes_equal_a_trace_at_the_control_period(config):
    """max_abs_e* and min_z at every sample are the running max |p_d - p| and min z of the samples
    so far, exactly; on a plant that sinks (standard BP, 1.4 x the mass), so that they move."""
    res = trace_at_control_period(config.fmu, {"m": 1.1 * 1.4, "method": 2}, 5.0)
    assert len(res) == 5001 and list(res["n_samples"]) == list(range(1, 5002))
    for a in "xyz":
        e = np.abs(res[f"{a}_d"] - res[a])
        assert np.array_equal(res[f"max_abs_e{a}"], np.maximum.accumulate(e))
        ise = 0.0
        for v in res[f"{a}_d"] - res[a]:  # the FMU's sum, in its order
            ise += v * v * PERIOD
        assert res[f"ise_{a}"][-1] == ise
    assert np.array_equal(res["min_z"], np.minimum.accumulate(res["z"]))
    assert res["max_abs_ez"][-1] > 0.3 and res["min_z"][-1] < -0.3  # they did move
    assert res["max_abs_ez"][-1] > res["max_abs_ez"][1000] and res["min_z"][-1] < res["min_z"][1000]


def test_running_extremes_follow_an_fmu_state_restore(config):
    """The extremes are part of the FMU state: restored with it (not kept from a later point), and
    a run continued from a restored state equals one that never left it."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(config.fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    out = [vr[n] for n in ("max_abs_ex", "max_abs_ey", "max_abs_ez", "min_z")]
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(config.fmu),
                  modelIdentifier=md.coSimulation.modelIdentifier, instanceName="extremes")
    s.instantiate()
    try:
        s.setReal([vr["m"]], [1.1 * 1.4])
        s.setInteger([vr["method"]], [2])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.doStep(0.0, 1.0)
        at_1s = s.getReal(out)
        state = s.getFMUstate()
        blob = s.serializeFMUstate(state)
        s.doStep(1.0, 4.0)
        at_5s = s.getReal(out)
        assert at_5s[2] > at_1s[2] and at_5s[3] < at_1s[3]
        s.setFMUstate(state)
        assert s.getReal(out) == at_1s
        s.doStep(1.0, 4.0)
        assert s.getReal(out) == at_5s
        back = s.deSerializeFMUstate(blob)
        s.setFMUstate(back)
        assert s.getReal(out) == at_1s
        s.freeFMUstate(back)
        s.freeFMUstate(state)
        s.terminate()
    finally:
        s.freeInstance()


def test_metrics_equal_a_trace_at_the_control_period(config):
    """The row of a run stepped at 1 s equals what a trace at every control period gives: the
    FMU's metrics at the end, max |e| and min z over every sample (exact), the RMS (to rounding:
    numpy sums the squares in another order)."""
    sample = mc.Sample(0, 1.13, 0.9, 1.1)
    row = mc.simulate_run(mc.FmuBlob.from_path(config.fmu), sample, 3, 10.0, 1.0)
    res = trace_at_control_period(config.fmu, {"m": 1.1 * 1.13, "Ix": 1.22 * 0.9, "Iy": 1.22 * 0.9,
                                               "Iz": 2.2 * 1.1, "method": 3}, 10.0)
    assert len(res) == row["n_samples"] == 10_001 and row["n_steps"] == 10
    for a in "xyz":
        e = res[f"{a}_d"] - res[a]
        assert row[f"max_abs_e{a}"] == float(np.max(np.abs(e)))
        assert row[f"rms_e{a}"] == pytest.approx(float(np.sqrt(np.mean(e * e))), rel=1e-12)
        assert row[f"ise_{a}"] == res[f"ise_{a}"][-1]
    assert row["min_z"] == res["z"].min()
    for i in range(1, 5):
        assert row[f"tv_U{i}"] == res[f"tv_U{i}"][-1]
        assert row[f"tv_U{i}_per_s"] == res[f"tv_U{i}"][-1] / 10.0
    for g in ("c_z", "eps_z", "c_psi", "eps_psi"):
        assert row[g] == res[g][-1]
    assert row["n_samples"] == res["n_samples"][-1] == 10_001


def test_metrics_do_not_depend_on_the_communication_step(config):
    """1 s, 10 ms (the earlier default) and 1 ms (every control period) steps: the same doubles in
    every metric, on a good and a sinking plant; only the number of steps differs."""
    blob = mc.FmuBlob.from_path(config.fmu)
    for sample, method in ((mc.Sample(0, 1.13, 0.9, 1.1), 3), (mc.Sample(1, 1.4, 1.0, 1.0), 2)):
        rows = {h: mc.simulate_run(blob, sample, method, 4.0, h) for h in (1.0, 0.01, 0.001)}
        assert [rows[h]["n_steps"] for h in rows] == [4, 400, 4000]
        same = [exact([{**r, "n_steps": 0}]) for r in rows.values()]
        assert same[0] == same[1] == same[2]
        assert rows[1.0]["status"] == "ok" and rows[1.0]["max_abs_ez"] > 0.1  # errors that matter


FACTORS = ("beta_z=uniform:0.2:0.4", "k_vel=normal:11:0.5", "n_waypoints=int:4:6", "eps_max=choice:5,10,20")


def test_factor_sampling(config):
    params = mc.fmu_parameters(config.fmu)
    factors = [mc.Factor.parse(f) for f in FACTORS]
    a = mc.sample_runs(200, 0.2, 0.2, 1, factors, params)
    assert a == mc.sample_runs(200, 0.2, 0.2, 1, factors, params)          # same seed: the same draws
    b = mc.sample_runs(200, 0.2, 0.2, 2, factors, params)
    assert [x.params for x in a] != [y.params for y in b]                 # another seed: others
    assert all(x.params[0][1] != y.params[0][1] for x, y in zip(a, b))
    plain = mc.sample_runs(200, 0.2, 0.2, 1)                              # drawn after the three uniforms:
    assert [(x.mass_factor, x.ixy_factor, x.iz_factor) for x in a] == \
        [(x.mass_factor, x.ixy_factor, x.iz_factor) for x in plain]       # existing seeds keep their plants
    assert mc.sample_runs(50, 0.2, 0.2, 1, factors, params) == a[:50]     # nor depend on the count
    names = [n for n, _ in a[0].params]
    assert names == ["beta_z", "k_vel", "n_waypoints", "eps_max"]
    v = {n: [dict(x.params)[n] for x in a] for n in names}
    assert all(0.2 <= x <= 0.4 for x in v["beta_z"]) and len(set(v["beta_z"])) == 200
    assert abs(np.mean(v["k_vel"]) - 11) < 0.15 and abs(np.std(v["k_vel"]) - 0.5) < 0.1
    assert set(v["n_waypoints"]) == {4, 5, 6} and all(type(x) is int for x in v["n_waypoints"])
    assert set(v["eps_max"]) == {5.0, 10.0, 20.0} and all(type(x) is float for x in v["eps_max"])
    # the documented derivation: after the three uniforms, one draw per factor in order
    rng = mc.run_rng(1, 7)
    rng.uniform(size=3)
    assert a[7].params[0][1] == rng.uniform(0.2, 0.4) and a[7].params[1][1] == rng.normal(11, 0.5)
    assert a[7].params[2][1] == 4 + rng.integers(3) and a[7].params[3][1] == (5.0, 10.0, 20.0)[rng.integers(3)]


def test_factor_types_and_ranges_from_the_model_description():
    """Boolean, Enumeration and Integer parameters (the closed-loop FMU's are Real, one Integer and
    the excluded method), as the XML declares them."""
    params = {"flag": mc.ParamInfo("flag", "Boolean"),
              "mode": mc.ParamInfo("mode", "Enumeration", 1, 3, (("a", 1), ("b", 2), ("c", 3))),
              "turb_seed": mc.ParamInfo("turb_seed", "Integer", 0, None),
              "tau_motor": mc.ParamInfo("tau_motor", "Real", 0.0, 0.1)}
    f = [mc.Factor.parse(t) for t in ("flag=choice:true,false", "mode=choice:a,c", "turb_seed=seed",
                                      "tau_motor=uniform:0:0.05")]
    s = mc.sample_runs(100, 0.2, 0.2, 3, f, params)
    assert {dict(x.params)["flag"] for x in s} == {True, False}
    assert {dict(x.params)["mode"] for x in s} == {1, 3}
    seeds = [dict(x.params)["turb_seed"] for x in s]
    assert all(0 <= x <= 2**31 - 1 for x in seeds) and len(set(seeds)) == 100
    for text, says in (("mode=choice:d", "value 'd': parameter mode is an Enumeration"),
                       ("mode=int:1:4", "4 outside mode's range one of the items a (1), b (2), c (3)"),
                       ("flag=choice:maybe", "parameter flag is a Boolean"),
                       ("flag=int:0:1", "int draws a whole number, but flag is a Boolean"),
                       ("turb_seed=int:-1:5", "-1 outside turb_seed's range [0, +inf]"),
                       ("tau_motor=choice:0.2", "0.2 outside tau_motor's range [0.0, 0.1]"),
                       ("tau_motor=normal:0.05:1", "outside tau_motor's range [0.0, 0.1]"),
                       ("wind=uniform:0:1", "the FMU has no parameter named 'wind'")):
        with pytest.raises(ValueError) as e:
            mc.sample_runs(100, 0.2, 0.2, 3, [mc.Factor.parse(text)], params)
        assert says in str(e.value) and str(e.value).startswith("factor "), (text, str(e.value))
    with pytest.raises(ValueError, match="sampled twice"):
        mc.resolve_factors([mc.Factor.parse("flag=choice:1"), mc.Factor.parse("flag=choice:0")], params)


def test_factor_values_reach_the_fmu(config, tmp_path):
    """A factor is set on the FMU by name: a run with n_waypoints = 2 (the start and Table 3's
    first waypoint only) and beta_z = 0.4 differs from the default, equals a direct simulate_fmu
    with those values, and the study writes the factor columns, read back exactly."""
    sample = mc.Sample(0, 1.0, 1.0, 1.0, (("n_waypoints", 2), ("beta_z", 0.4)))
    blob = mc.FmuBlob.from_path(config.fmu)
    row = mc.simulate_run(blob, sample, 3, 4.0, 1.0)
    default = mc.simulate_run(blob, mc.Sample(0, 1.0, 1.0, 1.0), 3, 4.0, 1.0)
    assert row["ise_x"] != default["ise_x"] and row["n_waypoints"] == 2 and row["beta_z"] == 0.4
    res = trace_at_control_period(config.fmu, {"n_waypoints": 2, "beta_z": 0.4, "method": 3}, 4.0)
    assert row["ise_x"] == res["ise_x"][-1] and row["max_abs_ex"] == res["max_abs_ex"][-1]
    out = tmp_path / "f"
    assert mc.main(["--runs", "3", "--methods", "3", "--serial", "--duration", "1", "--seed", "4", "--quiet",
                    "--no-plots", "--factor", "n_waypoints=int:2:6", "--factor", "beta_z=uniform:0.2:0.4",
                    "--fmu", config.fmu, "--out", str(out)]) == 0
    rows = mc.read_runs_csv(out / "runs.csv")
    head = (out / "runs.csv").read_text().splitlines()[0].split(",")
    assert head[head.index("Iz") + 1:head.index("Iz") + 3] == ["n_waypoints", "beta_z"]
    cfg = mc.StudyConfig(runs=3, methods=(3,), seed=4, duration=1.0, fmu=config.fmu,
                         factors=("n_waypoints=int:2:6", "beta_z=uniform:0.2:0.4"))
    again = mc.run_study(cfg, serial=True).rows
    assert exact(rows) == exact(again)
    assert [(r["n_waypoints"], r["beta_z"]) for r in rows] == [(r["n_waypoints"], r["beta_z"]) for r in again]
    assert all(type(r["n_waypoints"]) is int for r in rows)
    assert "factors, drawn after those in this order: n_waypoints=int:2:6, beta_z=uniform:0.2:0.4" in \
        (out / "summary.md").read_text()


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
    assert study["task_wall_s"] > 0 and study["task_cpu_s"] > 0  # the tasks' own time, not in runs.csv
    assert not any(k.startswith("_") for k in rows[0])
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
    # factors: refused before any run (a run would take seconds; these return at once)
    for bad, says in ((["--factor", "no_such_parameter=uniform:0:1"], "the FMU has no parameter named 'no_such_parameter'"),
                      (["--factor", "k_dec=uniform:0.5:1.5"], "1.5 outside k_dec's range [5e-324, 0.9999999999999999]"),
                      (["--factor", "n_waypoints=int:1:11"], "11 outside n_waypoints's range [1, 10]"),
                      (["--factor", "n_waypoints=uniform:1:3"], "uniform draws a Real, but n_waypoints is an Integer"),
                      (["--factor", "m=uniform:1:2"], "m is not a factor (set by --mass-spread)"),
                      (["--factor", "beta_z=triangle:0:1"], "unknown distribution 'triangle'"),
                      (["--factor", "beta_z"], "write NAME=uniform:LO:HI"),
                      (["--factor", "eta=normal:0.5:1"], "outside eta's range")):
        assert mc.main(["--serial", "--runs", "50", "--duration", "1", "--out", "/nonexistent/never", *bad,
                        "--fmu", config.fmu]) == 2, bad
        err = capsys.readouterr().err
        assert err.startswith("error: factor ") and says in err, (bad, err)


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
