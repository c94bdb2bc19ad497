"""Monte Carlo robustness study of QuadrotorClosedLoop.fmu.

Each run draws a true plant (mass and inertia scaled by random factors; the controller keeps its
nominal model, the ``ctrl_*`` parameters, at their defaults), optionally further parameters of the
FMU (``--factor NAME=DIST``), and simulates the closed-loop FMU (trajectory -> controller -> plant
inside one instance at its internal ``control_period``, 1 ms by default, never changed here) with
every requested method, in communication steps of ``output_interval`` (1 s by default): the metrics
are the FMU's own running metrics, exact over every control period, read once at the end.

Sampling (documented contract; same seed -> identical study):
    run i uses ``numpy.random.Generator(PCG64(SeedSequence(seed).spawn(runs)[i]))``, i.e. the
    seed sequence with entropy ``seed`` and spawn key ``(i,)``: run i's sample does not depend on
    how many runs the study has, nor on where or in which order the runs are executed. It draws,
    in this order, three independent uniforms:
        mass_factor ~ U[1 - mass_spread,    1 + mass_spread]     m  = m0 * mass_factor
        ixy_factor  ~ U[1 - inertia_spread, 1 + inertia_spread]  Ix = Ix0 * ixy_factor,
                                                                 Iy = Iy0 * ixy_factor
        iz_factor   ~ U[1 - inertia_spread, 1 + inertia_spread]  Iz = Iz0 * iz_factor
    (m0, Ix0, Iy0, Iz0: the FMU's start values, Table 1), then one draw per ``--factor``, in the
    order given (so a study without factors, or with factors appended, keeps its plants):
        NAME=uniform:LO:HI     rng.uniform(LO, HI)                    (Real)
        NAME=normal:MU:SIGMA   rng.normal(MU, SIGMA)                  (Real)
        NAME=int:LO:HI         rng.integers(LO, HI + 1), LO..HI       (Integer, Enumeration)
        NAME=seed              int:MIN:MAX over the declared range, 0..2^31-1 where the XML
                               gives none (Integer; e.g. the seed of an FMU-internal generator)
        NAME=choice:a,b,c      one of the values, rng.integers(count)  (any type; Enumeration
                               items by name or value, Boolean true/false/1/0)
    NAME is any parameter of the FMU's modelDescription, set with the type it declares; a name it
    does not have, a distribution that does not fit the type, or a value outside the declared
    min/max (or enumeration items) is refused before any run, naming the factor (a normal draw
    outside the range names the run). m, Ix, Iy, Iz, method and control_period are not factors
    (the spreads, --methods, the FMU's default). Every method of a run sees the same sample
    (common random numbers, so methods compare pairwise).

Metrics of a run (one row of runs.csv), all the FMU's running metrics over every control period
k = 0..K (K: the last sample reached), exact whatever the communication step:
    rms_ex, rms_ey, rms_ez       sqrt(ise / (n_samples * control_period)), from the FMU's ISE;
    rms_ex_ise, ...              the same values (the name earlier versions gave the exact RMS);
    max_abs_ex/ey/ez, min_z      the FMU's max_abs_e* and min_z: max |p_d - p| and min z;
    ise_x/y/z, tv_U1..tv_U4      the FMU's ISE and tv_Ui = sum |U_k - U_(k-1)|; tv_Ui_per_s =
                                 tv_Ui / t_end as in docs/metrics.md;
    c_z, eps_z, c_psi, eps_psi   the final gains.
    status                       ok | fmu_error (the FMU refused a step or a value: the run
                                 diverged; the run is taken back to its last good communication
                                 point and stepped on one control period at a time, so the
                                 metrics cover every sample up to the last good one, t_end) |
                                 task_error (no result: the task raised, or its worker process
                                 died every time it ran it; `error` says which run and why).
    failed                       status != ok, or max_abs_ez > ez_limit (0.5 m by default).

Execution: ``run_study`` runs the runs (one per sample and method) serially in this process, on an
embedded dask LocalCluster (n_workers, threads_per_worker=1, processes=True), or on an existing
cluster (``scheduler="tcp://HOST:8786"``), ``batch`` runs (8) per dask task. The FMU's bytes are sent to the cluster once (as a task,
so that a worker's death cannot lose them); each worker process writes and extracts them once
(cached by SHA-256) and loads the shared library once (fmpy's FMU2Slave; fmi2DoStep goes through a
ctypes.CDLL handle, which releases the GIL during the step); every task instantiates,
runs and frees its own FMU instance. Results are sorted by (run, method), so the table does not
depend on the execution order: a dask study equals a serial one exactly.
A worker process that dies is restarted (by its nanny) and its runs go elsewhere; a run that kills
every worker running it (allowed-failures + 1 times, then again when run alone) is reported as its
task_error row, and every other run completes.
"""

from __future__ import annotations

import argparse
import atexit
import csv
import ctypes
import dataclasses
import hashlib
import json
import math
import os
import re
import shutil
import sys
import tempfile
import threading
import time
import uuid
import zipfile
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

METHODS: dict[int, str] = {1: "two_smc", 2: "standard_bp", 3: "improved_bp"}
EZ_LIMIT = 0.5
# The default communication step: few steps per run (60 for the paper scenario), yet a diverging
# run stops within a second of simulated time and a long run still reports between its steps.
DEFAULT_STEP = 1.0
PACKAGE_DIR = Path(__file__).resolve().parent
REPO_ROOT = PACKAGE_DIR.parents[1]
DEFAULT_FMU = REPO_ROOT / "target" / "fmu" / "QuadrotorClosedLoop.fmu"
DEFAULT_OUT = Path("results") / "montecarlo"

# The FMU's outputs read at the end of a run (one fmi2GetReal call).
FINAL = ("ise_x", "ise_y", "ise_z", "tv_U1", "tv_U2", "tv_U3", "tv_U4",
         "max_abs_ex", "max_abs_ey", "max_abs_ez", "min_z",
         "c_z", "eps_z", "c_psi", "eps_psi", "n_samples")
_COL = {name: i for i, name in enumerate(FINAL)}

# The columns of runs.csv, in order (a study's --factor parameters follow "Iz", see columns()).
COLUMNS = (
    "run", "method", "method_name", "mass_factor", "ixy_factor", "iz_factor", "m", "Ix", "Iy", "Iz",
    "status", "failed", "failure_reason", "t_end", "n_samples", "n_steps",
    "rms_ex", "rms_ey", "rms_ez", "max_abs_ex", "max_abs_ey", "max_abs_ez", "min_z",
    "rms_ex_ise", "rms_ey_ise", "rms_ez_ise", "ise_x", "ise_y", "ise_z",
    "tv_U1", "tv_U2", "tv_U3", "tv_U4", "tv_U1_per_s", "tv_U2_per_s", "tv_U3_per_s", "tv_U4_per_s",
    "c_z", "eps_z", "c_psi", "eps_psi", "error",
)
# The metrics summarized per method (rms_e*_ise are the same values as rms_e*).
SUMMARY_METRICS = (
    "rms_ex", "rms_ey", "rms_ez",
    "max_abs_ex", "max_abs_ey", "max_abs_ez", "min_z", "ise_x", "ise_y", "ise_z",
    "tv_U1_per_s", "tv_U2_per_s", "tv_U3_per_s", "tv_U4_per_s", "c_z", "eps_z", "c_psi", "eps_psi",
)
PERCENTILES = (5, 50, 95)
# At most this many batches that dask gave up with KilledWorker have their runs run again alone
# (see _run_dask).
KILLED_RERUNS = 8
# Runs per dask task (the last batch may be smaller).
BATCH = 8
# Parameters that are not factors: set from the spreads, from --methods, or relied on as the
# FMU's default (the RMS divides by it).
NOT_FACTORS = {"m": "--mass-spread", "Ix": "--inertia-spread", "Iy": "--inertia-spread",
               "Iz": "--inertia-spread", "method": "--methods", "control_period": "the FMU's default"}
SEED_RANGE = (0, 2**31 - 1)


# --- factors: any parameter of the FMU --------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class Factor:
    """One sampled FMU parameter: `name=kind:args` as on the command line (see the module docstring)."""
    name: str
    kind: str                  # uniform | normal | int | seed | choice
    args: tuple = ()           # (lo, hi) | (mu, sigma) | (lo, hi) | () | (value text, ...)

    @classmethod
    def parse(cls, text: str) -> "Factor":
        name, eq, spec = text.partition("=")
        name, spec = name.strip(), spec.strip()
        if not eq or not name or not spec:
            raise ValueError(f"factor {text!r}: write NAME=uniform:LO:HI, NAME=normal:MU:SIGMA, NAME=int:LO:HI, "
                             "NAME=seed or NAME=choice:a,b,c")
        kind, _, rest = spec.partition(":")
        kind = kind.strip().lower()

        def numbers(conv, n):
            parts = rest.split(":")
            if len(parts) != n:
                raise ValueError(f"factor {text!r}: {kind} takes {n} numbers separated by ':'")
            try:
                vals = tuple(conv(p.strip()) for p in parts)
            except ValueError:
                raise ValueError(f"factor {text!r}: {rest!r} are not {n} {conv.__name__} numbers") from None
            if conv is float and not all(math.isfinite(v) for v in vals):
                raise ValueError(f"factor {text!r}: the numbers must be finite")
            return vals

        if kind == "uniform":
            lo, hi = numbers(float, 2)
            if not lo <= hi:
                raise ValueError(f"factor {text!r}: uniform needs LO <= HI")
            return cls(name, kind, (lo, hi))
        if kind == "normal":
            mu, sigma = numbers(float, 2)
            if not sigma >= 0:
                raise ValueError(f"factor {text!r}: normal needs SIGMA >= 0")
            return cls(name, kind, (mu, sigma))
        if kind == "int":
            lo, hi = numbers(int, 2)
            if not lo <= hi:
                raise ValueError(f"factor {text!r}: int needs LO <= HI")
            return cls(name, kind, (lo, hi))
        if kind == "seed":
            if rest:
                raise ValueError(f"factor {text!r}: seed takes no arguments (its range is the parameter's)")
            return cls(name, kind, ())
        if kind == "choice":
            values = tuple(v.strip() for v in rest.split(","))
            if not rest or any(not v for v in values):
                raise ValueError(f"factor {text!r}: choice needs a comma list of values")
            return cls(name, kind, values)
        raise ValueError(f"factor {text!r}: unknown distribution {kind!r} (uniform, normal, int, seed, choice)")

    def text(self) -> str:
        sep = "," if self.kind == "choice" else ":"
        return f"{self.name}={self.kind}" + (":" + sep.join(str(a) for a in self.args) if self.args else "")


@dataclasses.dataclass(frozen=True)
class ParamInfo:
    """What the modelDescription declares about one parameter."""
    name: str
    type: str                          # Real | Integer | Boolean | Enumeration
    min: float | None = None
    max: float | None = None
    items: tuple[tuple[str, int], ...] = ()   # Enumeration: (name, value)


def fmu_parameters(fmu_path: str | os.PathLike) -> dict[str, ParamInfo]:
    """The FMU's parameters (causality parameter), from its modelDescription."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path), validate=False)
    out: dict[str, ParamInfo] = {}
    for v in md.modelVariables:
        if v.causality != "parameter":
            continue
        conv = float if v.type == "Real" else int
        lo = conv(v.min) if v.min is not None else None
        hi = conv(v.max) if v.max is not None else None
        items: tuple[tuple[str, int], ...] = ()
        if v.type == "Enumeration" and v.declaredType is not None:
            items = tuple((i.name, int(i.value)) for i in v.declaredType.items)
            if lo is None and items:
                lo = min(val for _, val in items)
            if hi is None and items:
                hi = max(val for _, val in items)
        out[v.name] = ParamInfo(v.name, v.type, lo, hi, items)
    return out


@dataclasses.dataclass(frozen=True)
class _Resolved:
    """A factor checked against its parameter: how to draw it and its value in the FMU's type."""
    factor: Factor
    info: ParamInfo
    values: tuple = ()        # choice: the values, converted
    lo: float = 0.0
    hi: float = 0.0


def _in_range(info: ParamInfo, value: float) -> bool:
    if info.type == "Enumeration" and info.items:
        return int(value) in {v for _, v in info.items}
    return (info.min is None or value >= info.min) and (info.max is None or value <= info.max)


def _range_text(info: ParamInfo) -> str:
    if info.type == "Enumeration" and info.items:
        return "one of the items " + ", ".join(f"{n} ({v})" for n, v in info.items)
    lo = "-inf" if info.min is None else repr(info.min)
    hi = "+inf" if info.max is None else repr(info.max)
    return f"[{lo}, {hi}] (the modelDescription's min/max)"


def _convert(info: ParamInfo, text: str, factor: Factor) -> Any:
    where = f"factor {factor.text()!r}: value {text!r}"
    if info.type == "Real":
        try:
            v = float(text)
        except ValueError:
            raise ValueError(f"{where} is not a number (parameter {info.name} is a Real)") from None
        if not math.isfinite(v):
            raise ValueError(f"{where} is not finite")
        return v
    if info.type == "Boolean":
        t = text.lower()
        if t in ("true", "1"):
            return True
        if t in ("false", "0"):
            return False
        raise ValueError(f"{where}: parameter {info.name} is a Boolean (true, false, 1, 0)")
    if info.type == "Enumeration":
        for n, val in info.items:
            if text == n:
                return val
    try:
        return int(text)
    except ValueError:
        kind = "an Enumeration item name or value" if info.type == "Enumeration" else "a whole number"
        raise ValueError(f"{where}: parameter {info.name} is an {info.type} ({kind})") from None


def resolve_factors(factors: Sequence[Factor], params: dict[str, ParamInfo]) -> list[_Resolved]:
    """Check every factor against the FMU's parameters (name, type, declared range); ValueError
    naming the factor otherwise."""
    out: list[_Resolved] = []
    seen: set[str] = set()
    for f in factors:
        if f.name in seen:
            raise ValueError(f"factor {f.text()!r}: {f.name} is sampled twice")
        seen.add(f.name)
        if f.name in NOT_FACTORS:
            raise ValueError(f"factor {f.text()!r}: {f.name} is not a factor (set by {NOT_FACTORS[f.name]})")
        info = params.get(f.name)
        if info is None:
            close = sorted(n for n in params if f.name.lower() in n.lower() or n.lower() in f.name.lower())
            hint = f"; similar: {', '.join(close[:8])}" if close else ""
            raise ValueError(f"factor {f.text()!r}: the FMU has no parameter named {f.name!r}{hint} "
                             f"({len(params)} parameters in its modelDescription)")
        if f.kind in ("uniform", "normal") and info.type != "Real":
            raise ValueError(f"factor {f.text()!r}: {f.kind} draws a Real, but {f.name} is an {info.type} "
                             "(use int:LO:HI or choice:...)")
        if f.kind in ("int", "seed") and info.type not in ("Integer", "Enumeration"):
            raise ValueError(f"factor {f.text()!r}: {f.kind} draws a whole number, but {f.name} is a {info.type}")
        r = _Resolved(f, info)
        if f.kind == "choice":
            values = tuple(_convert(info, a, f) for a in f.args)
            bad = [a for a, v in zip(f.args, values) if not _in_range(info, v)]
            if bad:
                raise ValueError(f"factor {f.text()!r}: {', '.join(bad)} outside {f.name}'s range {_range_text(info)}")
            r = dataclasses.replace(r, values=values)
        elif f.kind == "seed":
            lo = SEED_RANGE[0] if info.min is None else int(info.min)
            hi = SEED_RANGE[1] if info.max is None else int(info.max)
            r = dataclasses.replace(r, lo=lo, hi=hi)
        else:
            lo, hi = f.args
            if f.kind != "normal":
                for v in (lo, hi):
                    if not _in_range(info, v):
                        raise ValueError(f"factor {f.text()!r}: {v!r} outside {f.name}'s range {_range_text(info)}")
                if f.kind == "int" and info.type == "Enumeration":
                    bad = [v for v in range(lo, hi + 1) if not _in_range(info, v)]
                    if bad:
                        raise ValueError(f"factor {f.text()!r}: {bad[0]} outside {f.name}'s range {_range_text(info)}")
            r = dataclasses.replace(r, lo=lo, hi=hi)
        out.append(r)
    return out


def _draw(r: _Resolved, rng: np.random.Generator) -> Any:
    k = r.factor.kind
    if k == "uniform":
        return float(rng.uniform(r.lo, r.hi))
    if k == "normal":
        return float(rng.normal(r.lo, r.hi))
    if k in ("int", "seed"):
        return int(rng.integers(r.lo, r.hi + 1))
    return r.values[int(rng.integers(len(r.values)))]


# --- configuration and sampling ---------------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class StudyConfig:
    runs: int = 1000
    mass_spread: float = 0.2
    inertia_spread: float = 0.2
    methods: tuple[int, ...] = (1, 2, 3)
    seed: int = 1
    duration: float = 60.0
    output_interval: float = DEFAULT_STEP   # the communication step (the metrics do not depend on it)
    ez_limit: float = EZ_LIMIT
    fmu: str = str(DEFAULT_FMU)
    factors: tuple[Factor, ...] = ()

    def __post_init__(self):
        if self.runs < 0:
            raise ValueError(f"runs = {self.runs} must be >= 0")
        for name in ("mass_spread", "inertia_spread"):
            v = getattr(self, name)
            if not (0.0 <= v < 1.0):
                raise ValueError(f"{name} = {v} must be in [0, 1) (factors stay > 0)")
        if not self.methods or any(m not in METHODS for m in self.methods):
            raise ValueError(f"methods {self.methods} must be a non-empty subset of {sorted(METHODS)}")
        communication_steps(self.duration, self.output_interval)  # validates both
        if not self.ez_limit > 0:
            raise ValueError(f"ez_limit = {self.ez_limit} must be > 0")
        object.__setattr__(self, "factors", tuple(Factor.parse(f) if isinstance(f, str) else f
                                                  for f in self.factors))


@dataclasses.dataclass(frozen=True)
class Sample:
    """The random factors of one run (true plant = nominal * factor), and the values of the
    --factor parameters, in their order."""
    run: int
    mass_factor: float
    ixy_factor: float
    iz_factor: float
    params: tuple[tuple[str, Any], ...] = ()


def run_rng(seed: int, run: int) -> np.random.Generator:
    """Run `run`'s generator: PCG64 seeded by SeedSequence(seed).spawn(...)[run]."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed, spawn_key=(run,))))


def sample_runs(runs: int, mass_spread: float, inertia_spread: float, seed: int,
                factors: Sequence[Factor] = (), params: dict[str, ParamInfo] | None = None) -> list[Sample]:
    """The study's samples, run 0..runs-1 (see the module docstring for the distribution).
    `factors` need the FMU's parameters (`fmu_parameters`) to be checked and drawn."""
    resolved = resolve_factors(factors, params or {}) if factors else []
    out = []
    for i in range(runs):
        rng = run_rng(seed, i)
        mass = float(rng.uniform(1.0 - mass_spread, 1.0 + mass_spread))
        ixy = float(rng.uniform(1.0 - inertia_spread, 1.0 + inertia_spread))
        iz = float(rng.uniform(1.0 - inertia_spread, 1.0 + inertia_spread))
        drawn = []
        for r in resolved:
            v = _draw(r, rng)
            if not _in_range(r.info, v):
                raise ValueError(f"factor {r.factor.text()!r}: run {i} drew {v!r}, outside {r.info.name}'s range "
                                 f"{_range_text(r.info)}; narrow the distribution")
            drawn.append((r.info.name, v))
        out.append(Sample(i, mass, ixy, iz, tuple(drawn)))
    return out


def columns(factors: Sequence[Factor] = ()) -> tuple[str, ...]:
    """runs.csv's columns: COLUMNS with the factor parameters after Iz."""
    i = COLUMNS.index("Iz") + 1
    return COLUMNS[:i] + tuple(f.name for f in factors) + COLUMNS[i:]


def communication_steps(duration: float, output_interval: float) -> int:
    if not (math.isfinite(output_interval) and output_interval > 0):
        raise ValueError(f"output_interval = {output_interval} must be finite and > 0")
    if not (math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration = {duration} must be finite and > 0")
    n = round(duration / output_interval)
    if n < 1 or abs(n * output_interval - duration) > 1e-9 * duration:
        raise ValueError(f"duration = {duration} s must be a whole multiple of the communication step "
                         f"(--output-interval) {output_interval} s")
    return n


def parse_methods(text: str) -> tuple[int, ...]:
    """'all', or a comma list of method names or numbers: 'two_smc,3'."""
    if text.strip().lower() == "all":
        return tuple(sorted(METHODS))
    by_name = {v: k for k, v in METHODS.items()}
    out: list[int] = []
    for part in text.split(","):
        part = part.strip().lower()
        if part in by_name:
            m = by_name[part]
        elif part.isdigit() and int(part) in METHODS:
            m = int(part)
        else:
            raise ValueError(f"unknown method {part!r}: use all, or some of "
                             + ", ".join(f"{k}/{v}" for k, v in METHODS.items()))
        if m not in out:
            out.append(m)
    return tuple(sorted(out))


# --- the FMU, as a worker process holds it -------------------------------------------------------------

@dataclasses.dataclass(frozen=True)
class FmuBlob:
    """The FMU's bytes (sent to the workers once), named by their SHA-256."""
    name: str
    sha256: str
    data: bytes

    @classmethod
    def from_path(cls, path: str | os.PathLike) -> "FmuBlob":
        data = Path(path).read_bytes()
        return cls(Path(path).name, hashlib.sha256(data).hexdigest(), data)


class FmuError(Exception):
    pass


class _LoadedFmu:
    """One extracted FMU, its model description and its shared library, per process."""

    def __init__(self, blob: FmuBlob):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave

        self.dir = tempfile.mkdtemp(prefix=f"quadrotor-mc-{blob.sha256[:12]}-")
        atexit.register(shutil.rmtree, self.dir, True)
        path = os.path.join(self.dir, blob.name)
        with open(path, "wb") as f:
            f.write(blob.data)
        unzipdir = extract(path, unzipdir=os.path.join(self.dir, "unzipped"))
        md = read_model_description(path, validate=False)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.type = {v.name: v.type for v in md.modelVariables}
        self.start = {v.name: v.start for v in md.modelVariables if v.start is not None}
        self.control_period = float(self.start["control_period"])
        missing = [n for n in FINAL if n not in self.vr]
        if missing:
            raise FmuError(f"{blob.name} lacks the outputs {', '.join(missing)} (an FMU older than this study: "
                           "rebuild it with `cargo run --release -- package`)")
        # One library handle per process; every run instantiates and frees its own component.
        self.slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                               modelIdentifier=md.coSimulation.modelIdentifier, instanceName="montecarlo")
        self.lock = threading.Lock()  # the slave object holds one component at a time
        self.final_vr = (ctypes.c_uint * len(FINAL))(*[self.vr[n] for n in FINAL])
        # fmi2DoStep through a CDLL handle: it releases the GIL for the step (tens of ms at 1 s steps),
        # so that a dask worker's event loop (heartbeats, results, the next tasks) runs meanwhile. The
        # short calls through a PyDLL handle of the same library, which keeps the GIL.
        lib = ctypes.PyDLL(self.slave.dll._name)
        self.do_step = ctypes.CDLL(self.slave.dll._name).fmi2DoStep
        self.do_step.argtypes = [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int]
        self.do_step.restype = ctypes.c_int
        self.get_real = lib.fmi2GetReal
        self.get_real.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint), ctypes.c_size_t,
                                  ctypes.POINTER(ctypes.c_double)]
        self.get_real.restype = ctypes.c_int
        self.get_state = lib.fmi2GetFMUstate
        self.get_state.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_void_p)]
        self.get_state.restype = ctypes.c_int
        self.set_state = lib.fmi2SetFMUstate
        self.set_state.argtypes = [ctypes.c_void_p, ctypes.c_void_p]
        self.set_state.restype = ctypes.c_int
        self.free_state = lib.fmi2FreeFMUstate
        self.free_state.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_void_p)]
        self.free_state.restype = ctypes.c_int

    def nominal(self, name: str) -> float:
        return float(self.start[name])

    def simulate(self, params: dict[str, Any], method: int, duration: float, h: float
                 ) -> tuple[np.ndarray | None, float, int, str]:
        """Run one instance in communication steps of h; returns (the FINAL outputs at the last good
        communication point or None, its time t_end, successful doSteps, error text).

        When a step fails (the plant diverged, the controller refused a sample), the instance is set
        back to the FMU state saved at that step's start and stepped on one control period at a
        time up to the failure, so t_end and the metrics are those of the last good control period."""
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                               fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2True)
        from fmpy import calloc, free

        n = communication_steps(duration, h)
        messages: list[str] = []

        def logger(_env, _instance, status, _category, message):
            if status >= 2:  # discard, error, fatal
                messages.append(message.decode("utf-8", "replace") if message else "")

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        try:  # fmpy's proxy formats printf-style messages
            from fmpy.logging import addLoggerProxy
            addLoggerProxy(ctypes.byref(callbacks))
        except Exception:
            pass

        s = self.slave
        buf = (ctypes.c_double * len(FINAL))()
        final: np.ndarray | None = None
        t_end = 0.0
        steps = 0
        error = ""
        state = ctypes.c_void_p()
        with self.lock:
            s.instantiate(callbacks=callbacks, loggingOn=False)
            component = s.component
            do_step, get_real, vr, nvr = self.do_step, self.get_real, self.final_vr, len(FINAL)
            try:
                by_type: dict[str, list[tuple[int, Any]]] = {}
                for k, v in params.items():
                    by_type.setdefault(self.type[k], []).append((self.vr[k], v))
                for ty, pairs in by_type.items():
                    refs, vals = [r for r, _ in pairs], [v for _, v in pairs]
                    if ty == "Real":
                        s.setReal(refs, [float(v) for v in vals])
                    elif ty == "Boolean":
                        s.setBoolean(refs, [bool(v) for v in vals])
                    else:  # Integer, Enumeration
                        s.setInteger(refs, [int(v) for v in vals])
                s.setInteger([self.vr["method"]], [method])
                s.setupExperiment(startTime=0.0, stopTime=duration)
                s.enterInitializationMode()
                s.exitInitializationMode()
                t = 0.0
                for k in range(n):
                    if self.get_state(component, ctypes.byref(state)) > 1:
                        raise FmuError("fmi2GetFMUstate failed")
                    if do_step(component, t, h, fmi2True) > 1:  # fmi2Discard, fmi2Error, fmi2Fatal
                        t_end, steps, final = self._refine(component, state, t, h, steps, messages)
                        raise FmuError("fmi2DoStep failed")
                    steps += 1
                    t = (k + 1) * h
                if get_real(component, vr, nvr, buf) > 1:
                    raise FmuError("fmi2GetReal failed")
                final = np.array(buf)
                t_end = t
                if not np.all(np.isfinite(final)):
                    final = None
                    raise FmuError("non-finite output")
                s.terminate()
            except Exception as e:  # the FMU refused a value or a step: the run diverged
                detail = "; ".join(messages[-3:])
                error = f"{type(e).__name__}: {e}" + (f" [{detail}]" if detail else "")
            finally:
                if state:
                    self.free_state(component, ctypes.byref(state))
                s.fmi2FreeInstance(component)
                s.component = None
        return final, t_end, steps, error

    def _refine(self, component, state, t0: float, h: float, steps: int, messages: list[str]
                ) -> tuple[float, int, np.ndarray | None]:
        """After a failed step (t0, h): back to the state saved at t0, then one control period at a
        time until the failure; (time, successful doSteps, FINAL outputs) at the last good one."""
        from fmpy.fmi2 import fmi2True

        buf = (ctypes.c_double * len(FINAL))()
        if self.set_state(component, state) > 1:
            return t0, steps, None
        good: np.ndarray | None = None
        t = t0
        if self.get_real(component, self.final_vr, len(FINAL), buf) <= 1:
            good = np.array(buf)
        period = self.control_period
        for j in range(round(h / period)):
            if self.do_step(component, t, period, fmi2True) > 1:
                break
            steps += 1
            t = t0 + (j + 1) * period
            if self.get_real(component, self.final_vr, len(FINAL), buf) > 1:
                break
            good = np.array(buf)
        if good is not None and not np.all(np.isfinite(good)):
            good = None
        return t, steps, good


_FMUS: dict[str, _LoadedFmu] = {}
_FMUS_LOCK = threading.Lock()


def load_fmu(blob: FmuBlob) -> _LoadedFmu:
    """This process' copy of the FMU (written, extracted and loaded on first use)."""
    with _FMUS_LOCK:
        fmu = _FMUS.get(blob.sha256)
        if fmu is None:
            fmu = _FMUS[blob.sha256] = _LoadedFmu(blob)
        return fmu


def cached_fmus() -> dict[str, str]:
    """This process' extracted FMUs: SHA-256 -> folder (`client.run(cached_fmus)` asks the workers)."""
    with _FMUS_LOCK:
        return {k: v.dir for k, v in _FMUS.items()}


# --- one run ---------------------------------------------------------------------------------------

def _row_base(sample: Sample, method: int) -> dict[str, Any]:
    row: dict[str, Any] = {c: math.nan for c in COLUMNS}
    row.update(run=sample.run, method=method, method_name=METHODS.get(method, str(method)),
               mass_factor=sample.mass_factor, ixy_factor=sample.ixy_factor, iz_factor=sample.iz_factor,
               status="ok", failed=0, failure_reason="", error="", n_samples=0, n_steps=0)
    row.update(sample.params)
    return row


def simulate_run(blob: FmuBlob, sample: Sample, method: int, duration: float, output_interval: float,
                 ez_limit: float = EZ_LIMIT) -> dict[str, Any]:
    """One closed-loop run of `sample` with `method`: the row of runs.csv (never raises for a
    diverging plant: an FMU error is reported as status fmu_error)."""
    fmu = load_fmu(blob)
    row = _row_base(sample, method)
    params = {
        "m": fmu.nominal("m") * sample.mass_factor,
        "Ix": fmu.nominal("Ix") * sample.ixy_factor,
        "Iy": fmu.nominal("Iy") * sample.ixy_factor,
        "Iz": fmu.nominal("Iz") * sample.iz_factor,
    }
    params.update(sample.params)
    row.update(params)
    final, t_end, steps, error = fmu.simulate(params, method, duration, output_interval)
    period = fmu.control_period
    row.update(t_end=t_end, n_steps=steps)
    if final is not None:
        n_samples = int(final[_COL["n_samples"]])
        row["n_samples"] = n_samples
        for a in "xyz":
            ise = float(final[_COL[f"ise_{a}"]])
            row[f"ise_{a}"] = ise
            row[f"rms_e{a}"] = row[f"rms_e{a}_ise"] = math.sqrt(ise / (n_samples * period))
            row[f"max_abs_e{a}"] = float(final[_COL[f"max_abs_e{a}"]])
        row["min_z"] = float(final[_COL["min_z"]])
        for i in range(1, 5):
            tv = float(final[_COL[f"tv_U{i}"]])
            row[f"tv_U{i}"] = tv
            row[f"tv_U{i}_per_s"] = tv / t_end if t_end > 0 else math.nan
        for g in ("c_z", "eps_z", "c_psi", "eps_psi"):
            row[g] = float(final[_COL[g]])
    if error:
        row.update(status="fmu_error", failed=1, failure_reason="fmu_error", error=error)
    elif not row["max_abs_ez"] <= ez_limit:
        row.update(failed=1, failure_reason=f"max_abs_ez>{ez_limit:g}")
    return row


def task_error_row(sample: Sample, method: int, exc: BaseException, worker_died: bool = False,
                   alone: bool = True) -> dict[str, Any]:
    """The row of a run without a result: the task raised `exc`, or (worker_died) dask gave it up
    because the worker process running it died every time (KilledWorker; `alone`: with no other run
    on that worker, so this run is what kills it)."""
    row = _row_base(sample, method)
    error = f"{type(exc).__name__}: {exc}"
    if worker_died:
        n = getattr(exc, "allowed_failures", None)
        times = f"{n + 1} times" if isinstance(n, int) else "repeatedly"
        what = (f"run {sample.run} ({METHODS.get(method, method)}, mass_factor {sample.mass_factor!r}, "
                f"ixy_factor {sample.ixy_factor!r}, iz_factor {sample.iz_factor!r}"
                + "".join(f", {k} {v!r}" for k, v in sample.params) + ")")
        if alone:
            error = (f"worker died: {what} killed the worker process running it {times}, run alone "
                     f"(no other run of the study on the cluster) [{error}]")
        else:
            error = (f"worker died: the worker process running {what} died, {times}; not run again alone "
                     f"(more than {KILLED_RERUNS} batches of runs lost their workers) [{error}]")
    row.update(status="task_error", failed=1, failure_reason="task_error", error=error)
    return row


def _fmu_bytes(blob: FmuBlob) -> FmuBlob:
    """The dask task holding the FMU's bytes (see _run_dask)."""
    return blob


def _run_task(sample: Sample, method: int, *, blob: FmuBlob, duration: float, output_interval: float,
              ez_limit: float) -> dict[str, Any]:
    # run_study looks this up by name when it submits; tests/python/test_montecarlo_errors.py
    # replaces it (monkeypatch) with a task that kills its worker process.
    wall, cpu = time.perf_counter(), time.thread_time()
    row = simulate_run(blob, sample, method, duration, output_interval, ez_limit)
    # The task's own cost, for study.json (taken out of the row before it is kept: runs.csv must
    # not depend on timing).
    row[_TASK_TIME] = (time.perf_counter() - wall, time.thread_time() - cpu)
    return row


_TASK_TIME = "_task_wall_cpu_s"


def _run_batch(pairs: Sequence[tuple[Sample, int]], *, task: Callable[..., dict[str, Any]],
               **kw: Any) -> list[dict[str, Any]]:
    """The dask task: several runs one after the other (one dask task per run costs the scheduler,
    the client and the worker several ms of CPU each, a third of a run's own cost). A run that
    raises gives its task_error row; the others are not affected."""
    rows = []
    for s, m in pairs:
        try:
            rows.append(task(s, m, **kw))
        except Exception as e:
            rows.append(task_error_row(s, m, e))
    return rows


# --- progress ----------------------------------------------------------------------------------------

class Progress:
    """tqdm when installed, else a textual line on stderr (rewritten in place on a terminal)."""

    def __init__(self, total: int, enabled: bool = True, desc: str = "runs"):
        self.total, self.enabled, self.desc = total, enabled and total > 0, desc
        self.done, self.failed = 0, 0
        self.t0 = self.last = time.perf_counter()
        self._bar = None
        if self.enabled:
            try:
                from tqdm import tqdm  # optional
                self._bar = tqdm(total=total, desc=desc, unit="run", file=sys.stderr)
            except ImportError:
                self._bar = None

    def update(self, failed: bool = False) -> None:
        self.done += 1
        self.failed += bool(failed)
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(1)
            self._bar.set_postfix(failed=self.failed, refresh=False)
            return
        now = time.perf_counter()
        tty = sys.stderr.isatty()
        step = max(1, self.total // 20)
        if self.done == self.total or (tty and now - self.last >= 0.5) or (not tty and self.done % step == 0):
            self.last = now
            rate = self.done / max(now - self.t0, 1e-9)
            eta = (self.total - self.done) / rate if rate > 0 else math.inf
            line = (f"{self.desc}: {self.done}/{self.total} ({100 * self.done / self.total:5.1f} %), "
                    f"{self.failed} failed, {rate:.1f} runs/s, ETA {eta:.0f} s")
            print(("\r" + line + " " * 4) if tty else line, end="" if tty and self.done < self.total else "\n",
                  file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()


# --- the study -----------------------------------------------------------------------------------------

@dataclasses.dataclass
class StudyResult:
    config: StudyConfig
    rows: list[dict[str, Any]]
    wall_s: float        # from the first task submitted to the last result (cluster start excluded)
    executor: str
    fmu_sha256: str
    startup_s: float = 0.0  # starting/connecting the cluster
    task_wall_s: float = 0.0  # the tasks' own time, summed (in the workers: from start to return)
    task_cpu_s: float = 0.0   # their CPU time (thread_time), summed; below task_wall_s on a busy machine

    @property
    def runs_per_s(self) -> float:
        return len(self.rows) / self.wall_s if self.wall_s > 0 else math.nan


def _package_zip(directory: str) -> str:
    """python/quadrotor_fmu as a zip, for client.upload_file on an external cluster."""
    path = os.path.join(directory, "quadrotor_fmu_pkg.zip")
    with zipfile.ZipFile(path, "w") as z:
        for f in sorted(PACKAGE_DIR.glob("*.py")):
            z.write(f, f"quadrotor_fmu/{f.name}")
    return path


def run_study(config: StudyConfig, *, serial: bool = False, scheduler: str | None = None,
              workers: int = 2, samples: Sequence[Sample] | None = None, progress: bool = False,
              on_row: Callable[[dict[str, Any]], None] | None = None, batch: int = BATCH) -> StudyResult:
    """Run every (sample, method) of the study; rows sorted by (run, method).

    serial=True: in this process, no dask. Else on dask.distributed: `scheduler` (an existing
    cluster, used as it is) or an embedded LocalCluster(n_workers=workers, threads_per_worker=1,
    processes=True), `batch` runs per dask task. `samples` replaces the drawn ones (e.g. a chosen
    mass factor)."""
    if batch < 1:
        raise ValueError(f"batch = {batch} must be >= 1")
    if samples is None:
        params = fmu_parameters(config.fmu) if config.factors else None
        samples = sample_runs(config.runs, config.mass_spread, config.inertia_spread, config.seed,
                              config.factors, params)
    blob = FmuBlob.from_path(config.fmu)
    tasks = [(s, m) for s in samples for m in config.methods]
    kw = dict(duration=config.duration, output_interval=config.output_interval, ez_limit=config.ez_limit)
    bar = Progress(len(tasks), enabled=progress)
    rows: list[dict[str, Any]] = []

    def take(row: dict[str, Any]) -> None:
        w, c = row.pop(_TASK_TIME, (0.0, 0.0))
        timing["task_wall_s"] += w
        timing["task_cpu_s"] += c
        rows.append(row)
        bar.update(bool(row["failed"]))
        if on_row is not None:
            on_row(row)

    timing = {"t0": time.perf_counter(), "startup_s": 0.0, "task_wall_s": 0.0, "task_cpu_s": 0.0}
    try:
        if serial:
            executor = "serial"
            for s, m in tasks:
                take(_run_task(s, m, blob=blob, **kw))
        else:
            executor = _run_dask(tasks, blob, kw, scheduler, workers, take, timing, batch)
    finally:
        bar.close()
    wall = time.perf_counter() - timing["t0"]
    rows.sort(key=lambda r: (r["run"], r["method"]))
    return StudyResult(config, rows, wall, executor, blob.sha256, timing["startup_s"], timing["task_wall_s"],
                       timing["task_cpu_s"])


def _run_dask(tasks, blob, kw, scheduler, workers, take, timing, batch) -> str:
    from dask.distributed import Client, KilledWorker, LocalCluster, as_completed

    cluster = None
    t_start = time.perf_counter()
    if scheduler:
        client = Client(scheduler)
        executor = f"dask {scheduler}"
        with tempfile.TemporaryDirectory() as tmp:
            # Workers of an existing cluster may not have this package on their path.
            client.upload_file(_package_zip(tmp))
    else:
        if workers < 1:
            raise ValueError(f"workers = {workers} must be >= 1")
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        executor = f"dask LocalCluster({workers} worker{'' if workers == 1 else 's'} x 1 thread)"
    try:
        token = uuid.uuid4().hex[:8]
        # The FMU's bytes go to the cluster as a task that returns them, not as scattered data: when
        # a worker dies (a run crashed it, or it was lost) with the only copy, the scheduler recomputes
        # a task's result from its spec, while scattered data would be lost for good and every pending
        # run cancelled with it. Each worker fetches the copy once, on its first run.
        blob_future = client.submit(_fmu_bytes, blob, key=f"quadrotor-mc-fmu-{token}", pure=False)
        timing["t0"] = time.perf_counter()
        timing["startup_s"] = timing["t0"] - t_start
        batches = [tasks[i:i + batch] for i in range(0, len(tasks), batch)]
        keys = [f"quadrotor-mc-{token}-run{b[0][0].run}-m{b[0][1]}-x{len(b)}" for b in batches]
        # The task function is looked up here, by name (tests replace it), and sent with the batches.
        futures = client.map(_run_batch, batches, key=keys, task=_run_task, blob=blob_future, pure=False, **kw)
        which = {f.key: b for f, b in zip(futures, batches)}
        killed = []
        for fut in as_completed(futures):
            pairs = which[fut.key]
            try:
                rows = fut.result()
            except KilledWorker as e:
                killed.append((pairs, e))
                fut.release()
                continue
            except Exception as e:  # the task raised (or dask cancelled it): failed runs, not a crash
                rows = [task_error_row(s, m, e) for s, m in pairs]
            for row in rows:
                take(row)
            fut.release()
        # A worker process that dies (a run crashed it, or it was killed) is restarted by its nanny and
        # its batches go to other workers; a batch whose workers died allowed-failures + 1 times (3 + 1 by
        # default) fails with KilledWorker. Dask charges a death to every batch the worker held, the one it
        # was running and those queued behind it, so each run of such a batch runs again alone: the ones
        # that did not kill their worker complete, and only a run that kills its worker by itself is
        # reported (task_error).
        for i, (pairs, e) in enumerate(killed):
            for s, m in pairs:
                if i >= KILLED_RERUNS:  # something kills every worker: no point in killing more
                    take(task_error_row(s, m, e, worker_died=True, alone=False))
                    continue
                fut = client.submit(_run_task, s, m, key=f"quadrotor-mc-{token}-run{s.run}-m{m}-alone",
                                    blob=blob_future, pure=False, **kw)
                try:
                    row = fut.result()
                except KilledWorker as e2:
                    row = task_error_row(s, m, e2, worker_died=True)
                except Exception as e2:
                    row = task_error_row(s, m, e2)
                take(row)
                fut.release()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    return executor


# --- summary -------------------------------------------------------------------------------------------

def summarize(rows: Iterable[dict[str, Any]], methods: Sequence[int]) -> dict[str, Any]:
    """Per method: counts, failure rate and, over the completed runs (status ok; threshold
    failures included), mean, std (ddof = 1), percentiles 5/50/95 of every SUMMARY_METRICS."""
    rows = list(rows)
    out: dict[str, Any] = {}
    for m in methods:
        mine = [r for r in rows if r["method"] == m]
        ok = [r for r in mine if r["status"] == "ok"]
        n = len(mine)
        failures = sum(int(r["failed"]) for r in mine)
        entry: dict[str, Any] = {
            "method": m, "runs": n, "completed": len(ok),
            "fmu_errors": sum(r["status"] == "fmu_error" for r in mine),
            "task_errors": sum(r["status"] == "task_error" for r in mine),
            "ez_failures": sum(r["failure_reason"].startswith("max_abs_ez") for r in mine),
            "failures": failures,
            "failure_rate": failures / n if n else math.nan,
            "metrics": {},
        }
        for name in SUMMARY_METRICS:
            v = np.array([r[name] for r in ok], dtype=float)
            v = v[np.isfinite(v)]
            st: dict[str, float] = {"n": int(v.size)}
            if v.size:
                st["mean"] = float(np.mean(v))
                st["std"] = float(np.std(v, ddof=1)) if v.size > 1 else math.nan
                for p, q in zip(PERCENTILES, np.percentile(v, PERCENTILES)):
                    st[f"p{p}"] = float(q)
            else:
                st.update({"mean": math.nan, "std": math.nan, **{f"p{p}": math.nan for p in PERCENTILES}})
            entry["metrics"][name] = st
        out[METHODS[m]] = entry
    return out


# --- outputs -------------------------------------------------------------------------------------------

def _cell(v: Any) -> str:
    if isinstance(v, float):
        return repr(v)  # shortest round-trip text: the CSV holds the exact doubles
    return str(v)


def write_runs_csv(rows: Sequence[dict[str, Any]], path: Path, cols: Sequence[str] = COLUMNS) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(cols)
        for r in rows:
            w.writerow([_cell(r.get(c, math.nan)) for c in cols])


def read_runs_csv(path: Path) -> list[dict[str, Any]]:
    ints = {"run", "method", "failed", "n_samples", "n_steps"}
    strs = {"method_name", "status", "failure_reason", "error"}
    known = set(COLUMNS)

    def value(k: str, v: str) -> Any:
        if k in ints:
            return int(v)
        if k in strs:
            return v
        if k not in known and v in ("True", "False"):  # a Boolean factor
            return v == "True"
        if k not in known and re.fullmatch(r"-?[0-9]+", v):  # an Integer or Enumeration factor
            return int(v)
        return float(v)

    with open(path, newline="") as f:
        rd = csv.DictReader(f)
        return [{k: value(k, v) for k, v in r.items()} for r in rd]


def _json_safe(x: Any) -> Any:
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _json_safe(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_json_safe(v) for v in x]
    return x


def summary_markdown(result: StudyResult, summary: dict[str, Any]) -> str:
    c = result.config
    lines = [
        "# Monte Carlo study of QuadrotorClosedLoop.fmu", "",
        f"- runs: {c.runs} x methods {', '.join(METHODS[m] for m in c.methods)}; seed {c.seed}",
        f"- true plant: m = m0 * U[{1 - c.mass_spread:g}, {1 + c.mass_spread:g}], "
        f"Ix = Ix0 * f, Iy = Iy0 * f, Iz = Iz0 * f_z with f, f_z ~ U[{1 - c.inertia_spread:g}, "
        f"{1 + c.inertia_spread:g}] independently; controller: nominal model",
        *([f"- factors, drawn after those in this order: {', '.join(f.text() for f in c.factors)}"] if c.factors else []),
        f"- scenario: {c.duration:g} s in communication steps of {c.output_interval:g} s (control period: "
        "the FMU's, 1 ms); every metric is the FMU's running one, exact over every control period",
        f"- failure: FMU error (divergence), task error (no result, e.g. the run killed its worker) or "
        f"max |e_z| > {c.ez_limit:g} m",
        f"- executor: {result.executor}; wall {result.wall_s:.1f} s ({result.runs_per_s:.1f} runs/s; "
        f"cluster start {result.startup_s:.1f} s not included)",
        f"- FMU sha256: {result.fmu_sha256}", "",
        "| method | runs | failures | failure rate | FMU errors | task errors | max\\|e_z\\| > limit |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, e in summary.items():
        lines.append(f"| {name} | {e['runs']} | {e['failures']} | {e['failure_rate']:.3f} | "
                     f"{e['fmu_errors']} | {e['task_errors']} | {e['ez_failures']} |")
    lines += ["", "Statistics over the completed runs (status ok):", "",
              "| method | metric | n | mean | std | p5 | p50 | p95 |", "|---|---|---|---|---|---|---|---|"]
    for name, e in summary.items():
        for metric, st in e["metrics"].items():
            lines.append(f"| {name} | {metric} | {st['n']} | {st['mean']:.4g} | {st['std']:.4g} | "
                         f"{st['p5']:.4g} | {st['p50']:.4g} | {st['p95']:.4g} |")
    return "\n".join(lines) + "\n"


def write_outputs(result: StudyResult, out_dir: str | os.PathLike, plots: bool = True) -> dict[str, Path]:
    """runs.csv (+ runs.parquet with pyarrow), summary.csv/.json/.md, study.json, the figures."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    files: dict[str, Path] = {}
    summary = summarize(result.rows, result.config.methods)

    cols = columns(result.config.factors)
    files["runs.csv"] = out / "runs.csv"
    write_runs_csv(result.rows, files["runs.csv"], cols)
    try:
        import pyarrow as pa  # optional
        import pyarrow.parquet as pq
        table = pa.table({c: [r.get(c, math.nan) for r in result.rows] for c in cols})
        files["runs.parquet"] = out / "runs.parquet"
        pq.write_table(table, files["runs.parquet"])
    except ImportError:
        pass

    files["summary.csv"] = out / "summary.csv"
    with open(files["summary.csv"], "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["method", "runs", "failures", "failure_rate", "fmu_errors", "metric", "n", "mean", "std",
                    *[f"p{p}" for p in PERCENTILES]])
        for name, e in summary.items():
            for metric, st in e["metrics"].items():
                w.writerow([name, e["runs"], e["failures"], _cell(e["failure_rate"]), e["fmu_errors"], metric,
                            st["n"], _cell(st["mean"]), _cell(st["std"]), *[_cell(st[f"p{p}"]) for p in PERCENTILES]])
    files["summary.json"] = out / "summary.json"
    files["summary.json"].write_text(json.dumps(_json_safe(summary), indent=1) + "\n")
    files["summary.md"] = out / "summary.md"
    files["summary.md"].write_text(summary_markdown(result, summary))
    files["study.json"] = out / "study.json"
    files["study.json"].write_text(json.dumps(_json_safe({
        "config": dataclasses.asdict(result.config), "fmu_sha256": result.fmu_sha256,
        "executor": result.executor, "wall_s": result.wall_s, "startup_s": result.startup_s,
        "runs_per_s": result.runs_per_s, "tasks": len(result.rows),
        "task_wall_s": result.task_wall_s, "task_cpu_s": result.task_cpu_s,
        "sampling": "run i: Generator(PCG64(SeedSequence(seed, spawn_key=(i,)))); "
                    "mass_factor, ixy_factor, iz_factor = three uniform draws in this order, then one draw "
                    "per factor in config.factors' order",
    }), indent=1) + "\n")
    if plots:
        from quadrotor_fmu import plots as plotting
        files.update(plotting.write_plots(result.rows, result.config.methods, out, ez_limit=result.config.ez_limit))
    return files


# --- command line --------------------------------------------------------------------------------------

def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m quadrotor_fmu.montecarlo",
        description="Monte Carlo robustness study of QuadrotorClosedLoop.fmu over sampled true-plant mass and "
                    "inertia (controller keeps its nominal model) and any other FMU parameter (--factor), on "
                    "dask.distributed.")
    p.add_argument("--runs", type=int, default=1000, help="number of sampled plants (default 1000)")
    p.add_argument("--mass-spread", type=float, default=0.2, help="mass factor ~ U[1-s, 1+s] (default 0.2)")
    p.add_argument("--inertia-spread", type=float, default=0.2,
                   help="Ix=Iy factor and Iz factor ~ U[1-s, 1+s], independent (default 0.2)")
    p.add_argument("--methods", default="all", help="all, or a comma list of two_smc, standard_bp, improved_bp "
                                                    "(or 1, 2, 3); default all")
    p.add_argument("--seed", type=int, default=1, help="root seed (default 1)")
    p.add_argument("--fmu", default=str(DEFAULT_FMU), help=f"the closed-loop FMU (default {DEFAULT_FMU})")
    p.add_argument("--out", default=str(DEFAULT_OUT), help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--scheduler", default=None, help="address of an existing dask scheduler, tcp://HOST:8786 "
                                                     "(default: an embedded LocalCluster)")
    p.add_argument("--workers", type=int, default=2, help="worker processes of the embedded LocalCluster (default 2)")
    p.add_argument("--serial", action="store_true", help="run in this process without dask")
    p.add_argument("--batch", type=int, default=BATCH,
                   help=f"runs per dask task (default {BATCH}; the results do not depend on it)")
    p.add_argument("--duration", type=float, default=60.0, help="simulated time per run in s (default 60)")
    p.add_argument("--output-interval", "--step", dest="output_interval", type=float, default=DEFAULT_STEP,
                   help=f"communication step in s (default {DEFAULT_STEP:g}); the metrics are the FMU's, exact over "
                        "every control period whatever the step; a smaller step only costs more Python calls")
    p.add_argument("--factor", action="append", default=[], metavar="NAME=DIST",
                   help="also sample the FMU parameter NAME (repeatable; drawn after the mass and inertia factors, "
                        "in the order given): uniform:LO:HI, normal:MU:SIGMA, int:LO:HI, seed, choice:a,b,c")
    p.add_argument("--ez-limit", type=float, default=EZ_LIMIT,
                   help=f"a run with max |e_z| above this (m) is a failure (default {EZ_LIMIT})")
    p.add_argument("--no-plots", action="store_true", help="skip the figures")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        config = StudyConfig(runs=args.runs, mass_spread=args.mass_spread, inertia_spread=args.inertia_spread,
                             methods=parse_methods(args.methods), seed=args.seed, duration=args.duration,
                             output_interval=args.output_interval, ez_limit=args.ez_limit,
                             fmu=str(Path(args.fmu).resolve()), factors=tuple(args.factor))
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if not Path(config.fmu).is_file():
        print(f"error: {config.fmu} not found: build it with `cargo run --release -- package`", file=sys.stderr)
        return 2
    try:  # every factor against the FMU's parameters, and every draw in range, before any run
        samples = sample_runs(config.runs, config.mass_spread, config.inertia_spread, config.seed,
                              config.factors, fmu_parameters(config.fmu) if config.factors else None)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.batch < 1:
        print(f"error: --batch {args.batch} must be >= 1", file=sys.stderr)
        return 2
    result = run_study(config, serial=args.serial, scheduler=args.scheduler, workers=args.workers,
                       progress=not args.quiet, samples=samples, batch=args.batch)
    files = write_outputs(result, args.out, plots=not args.no_plots)
    summary = summarize(result.rows, config.methods)
    n = len(result.rows)
    print(f"{n} runs ({config.runs} plants x {len(config.methods)} method{'' if len(config.methods) == 1 else 's'}) on {result.executor}: "
          f"{result.wall_s:.1f} s wall, {result.runs_per_s:.2f} runs/s (+ {result.startup_s:.1f} s cluster start)")
    for name, e in summary.items():
        rz = e["metrics"]["rms_ez"]
        print(f"  {name:12s} failures {e['failures']}/{e['runs']} ({100 * e['failure_rate']:.1f} %), "
              f"RMS e_z p50 {rz['p50']:.3g} m, p95 {rz['p95']:.3g} m (exact, every control period)")
    errors = [r for r in result.rows if r["status"] == "task_error"]
    if errors:
        print(f"warning: {len(errors)} run(s) without a result (status task_error in runs.csv):", file=sys.stderr)
        for r in errors[:10]:
            print(f"  run {r['run']} {r['method_name']}: {r['error']}", file=sys.stderr)
        if len(errors) > 10:
            print(f"  ... and {len(errors) - 10} more", file=sys.stderr)
    print("wrote " + ", ".join(str(p) for p in files.values()))
    return 0


if __name__ == "__main__":
    # Re-enter through the importable module so that dask pickles quadrotor_fmu.montecarlo._run_task by
    # reference, not this __main__ copy.
    from quadrotor_fmu.montecarlo import main as _main

    sys.exit(_main())
