"""The Monte Carlo study (python/quadrotor_fmu/montecarlo.py) when a run kills its dask worker
process (the task_error path), on an embedded LocalCluster of worker processes:

- a run that kills its worker once (os._exit in the task, the first time only) is run again by dask
  on another worker: the study completes and equals the serial one bit for bit;
- a run that kills its worker every time is reported as that run's task_error (its row names the
  run, the method and the sample, and says the worker died), the command line warns about it, and
  every other run completes with the serial run's exact results, without hanging: the FMU's bytes
  must survive the death of every worker holding them, and runs that were only queued on a dying
  worker (dask charges the death to them too) must not be reported; on 2 workers and on 1.

The killing task replaces montecarlo._run_task (run_study submits it by that name); it counts its
deaths in files under tmp_path and refuses to kill the test process itself. About 10 s.
"""

from __future__ import annotations

import contextlib
import json
import os
import signal
import struct
import sys

import dask
import distributed  # noqa: F401  (its config defaults must exist before dask.config.set below)
import pytest

from conftest import FMU_DIR, REPO_ROOT, require_fmu

sys.path.insert(0, str(REPO_ROOT / "python"))
from quadrotor_fmu import montecarlo as mc  # noqa: E402

CLOSED_LOOP_FMU = FMU_DIR / "QuadrotorClosedLoop.fmu"
SMALL = dict(runs=4, mass_spread=0.2, inertia_spread=0.2, methods=(2, 3), seed=5, duration=2.0,
             output_interval=1.0)
TARGET = (1, 2)  # (run, method) of the task that kills its worker
DEADLINE_S = 90  # a hang fails the test (each study takes a few seconds)


def exact(rows):
    """Rows as tuples with every float as its bit pattern (NaN-safe, exact)."""
    return [tuple(struct.pack("<d", v).hex() if isinstance(v, float) else v for v in (r[c] for c in mc.COLUMNS))
            for r in rows]


@contextlib.contextmanager
def deadline(seconds: int):
    """Fail instead of hanging: SIGALRM interrupts the main thread's wait for the study."""
    def expired(_signum, _frame):
        raise TimeoutError(f"the study did not finish within {seconds} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def killing_task(deaths_dir, every_time: bool):
    """A replacement for montecarlo._run_task whose TARGET run kills its worker process with
    os._exit (every time, or only the first time), recording each death as a file. Defined here,
    not at module level, so that dask sends it to the workers by value."""
    test_pid = os.getpid()
    deaths_dir = str(deaths_dir)

    def task(sample, method, *, blob, duration, output_interval, ez_limit):
        if (sample.run, method) == TARGET:
            if os.getpid() == test_pid:
                raise RuntimeError("the killing task ran in the test process, not on a dask worker")
            if every_time or not os.listdir(deaths_dir):
                n = len(os.listdir(deaths_dir))
                with open(os.path.join(deaths_dir, f"death-{n}-pid{os.getpid()}"), "w"):
                    pass
                os._exit(17)
        return mc.simulate_run(blob, sample, method, duration, output_interval, ez_limit)

    return task


@pytest.fixture(scope="module")
def config() -> mc.StudyConfig:
    return mc.StudyConfig(fmu=str(require_fmu(CLOSED_LOOP_FMU)), **SMALL)


@pytest.fixture(scope="module")
def serial(config) -> mc.StudyResult:
    return mc.run_study(config, serial=True)


def worker_pids(deaths):
    return {int(p.name.rsplit("pid", 1)[1]) for p in deaths}


def test_worker_killed_once_is_retried_and_equals_serial(config, serial, tmp_path, monkeypatch):
    deaths_dir = tmp_path / "deaths"
    deaths_dir.mkdir()
    monkeypatch.setattr(mc, "_run_task", killing_task(deaths_dir, every_time=False))
    with deadline(DEADLINE_S):
        res = mc.run_study(config, workers=2)
    deaths = list(deaths_dir.iterdir())
    assert len(deaths) == 1 and os.getpid() not in worker_pids(deaths)  # a worker really died
    assert all(r["status"] == "ok" for r in res.rows)
    assert exact(res.rows) == exact(serial.rows)


@pytest.mark.parametrize("workers", [2, 1])
def test_run_that_kills_its_worker_is_reported_and_the_rest_completes(config, serial, tmp_path, monkeypatch,
                                                                      capsys, workers):
    deaths_dir = tmp_path / "deaths"
    deaths_dir.mkdir()
    monkeypatch.setattr(mc, "_run_task", killing_task(deaths_dir, every_time=True))
    out = tmp_path / "mc"
    argv = ["--runs", str(config.runs), "--mass-spread", "0.2", "--inertia-spread", "0.2", "--methods", "2,3",
            "--seed", str(config.seed), "--duration", str(config.duration), "--fmu", config.fmu,
            "--workers", str(workers), "--out", str(out), "--no-plots", "--quiet"]
    # dask gives a run up when allowed-failures + 1 workers died running it (default 3 + 1): 1 + 1
    # here, to halve the worker restarts (~1 s each); the embedded cluster's scheduler reads it
    with deadline(DEADLINE_S), dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        rc = mc.main(argv)
    err = capsys.readouterr().err
    assert rc == 0

    rows = mc.read_runs_csv(out / "runs.csv")
    assert [(r["run"], r["method"]) for r in rows] == [(r["run"], r["method"]) for r in serial.rows]
    by = {(r["run"], r["method"]): r for r in rows}
    without_result = {k: r["error"] for k, r in by.items() if r["status"] != "ok"}
    assert list(without_result) == [TARGET], without_result  # only the killing run, the rest completed
    # dask gave the run up after allowed-failures + 1 dead workers, then the study ran it again alone
    allowed = 1
    deaths = list(deaths_dir.iterdir())
    assert len(deaths) == 2 * (allowed + 1) and os.getpid() not in worker_pids(deaths)
    assert len(worker_pids(deaths)) == len(deaths)  # each death is another (restarted) worker process
    bad = by[TARGET]
    sample = mc.sample_runs(config.runs, 0.2, 0.2, config.seed)[TARGET[0]]
    assert (bad["status"], bad["failed"], bad["failure_reason"]) == ("task_error", 1, "task_error")
    assert bad["error"].startswith(f"worker died: run 1 (standard_bp, mass_factor {sample.mass_factor!r}, "
                                   f"ixy_factor {sample.ixy_factor!r}, iz_factor {sample.iz_factor!r}) killed "
                                   f"the worker process running it {allowed + 1} times, run alone")
    assert "KilledWorker" in bad["error"] and "-run1-m2-alone" in bad["error"]
    assert bad["mass_factor"] == sample.mass_factor and bad["n_steps"] == 0
    # every other run: the serial results, exactly (the CSV holds the exact doubles)
    assert exact(r for r in rows if (r["run"], r["method"]) != TARGET) == \
        exact(r for r in serial.rows if (r["run"], r["method"]) != TARGET)

    summary = json.loads((out / "summary.json").read_text())
    assert (summary["standard_bp"]["task_errors"], summary["standard_bp"]["runs"]) == (1, config.runs)
    assert summary["standard_bp"]["completed"] == config.runs - 1
    assert summary["improved_bp"]["task_errors"] == 0
    sb = summary["standard_bp"]
    assert (f"| standard_bp | 4 | {sb['failures']} | {sb['failure_rate']:.3f} | 0 | 1 | {sb['ez_failures']} |"
            in (out / "summary.md").read_text())
    # what the user sees on the terminal: which run, and why
    assert "warning: 1 run(s) without a result (status task_error in runs.csv):" in err
    assert "  run 1 standard_bp: worker died: run 1 (standard_bp" in err
