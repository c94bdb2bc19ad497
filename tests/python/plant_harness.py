"""A small host for driving the QuadrotorPlant FMU through fmpy's low-level FMU2Slave, with a log
capture per instance.

Why a log router: fmpy's native logger proxy (fmpy.logging.addLoggerProxy), which formats the
variadic message before handing it to Python, keeps ONE global Python target, the one passed by
its most recent call. Per-instance loggers would therefore all end up in the last one. Here every
instance gets its own callbacks struct whose `componentEnvironment` is a unique key, all pointing
at one dispatcher that routes each message by that key (the FMU hands the environment back with
every message). Messages with an unknown key (e.g. fmpy's own default callbacks) are printed like
fmpy's default logger does.
"""

from __future__ import annotations

import itertools
import math
from ctypes import byref
from dataclasses import dataclass

import numpy as np
from fmpy import calloc, free
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2LastSuccessfulTime,
)
from fmpy.logging import addLoggerProxy

STATES = ["x", "y", "z", "phi", "theta", "psi", "x_dot", "y_dot", "z_dot", "phi_dot", "theta_dot", "psi_dot"]
INPUTS = ["U1", "U2", "U3", "U4"]
STATUS = ["OK", "Warning", "Discard", "Error", "Fatal", "Pending"]


@dataclass
class LogMessage:
    instance: str
    status: int
    category: str
    message: str

    def __str__(self) -> str:
        return f"[{STATUS[self.status] if 0 <= self.status < 6 else self.status}] {self.instance} {self.category}: {self.message}"


_sinks: dict[int, list[LogMessage]] = {}
_keys = itertools.count(1)


def _dispatch(env, instance_name, status, category, message):
    msg = LogMessage(
        (instance_name or b"").decode("utf-8", "replace"),
        status,
        (category or b"").decode("utf-8", "replace"),
        (message or b"").decode("utf-8", "replace"),
    )
    sink = _sinks.get(env or 0)
    if sink is None:
        print(msg)
    else:
        sink.append(msg)


_C_LOGGER = fmi2CallbackLoggerTYPE(_dispatch)  # kept alive for the whole process
_C_CALLOC = fmi2CallbackAllocateMemoryTYPE(calloc)
_C_FREE = fmi2CallbackFreeMemoryTYPE(free)


def capturing_callbacks() -> tuple[fmi2CallbackFunctions, list[LogMessage]]:
    """A fresh callbacks struct whose log messages go to the returned list."""
    key = next(_keys)
    sink: list[LogMessage] = []
    _sinks[key] = sink
    cb = fmi2CallbackFunctions()
    cb.logger = _C_LOGGER
    cb.allocateMemory = _C_CALLOC
    cb.freeMemory = _C_FREE
    cb.componentEnvironment = key
    addLoggerProxy(byref(cb))  # the proxy's global target becomes _C_LOGGER (again)
    return cb, sink


def inputs_a(t: float, p: dict[str, float]) -> list[float]:
    """A smooth, non-trivial input history: climbs, rolls, pitches and yaws (gyroscopic terms on)."""
    hover = p["m"] * p["g"]
    return [hover * (1.0 + 0.1 * math.sin(2.0 * t)), 0.02 * math.cos(3.0 * t), -0.015 * math.sin(5.0 * t), 0.05]


def inputs_b(t: float, p: dict[str, float]) -> list[float]:
    """Another input history, different from inputs_a."""
    hover = p["m"] * p["g"]
    return [hover * (1.0 - 0.05 * math.cos(t)), -0.01, 0.03 * math.cos(2.0 * t), -0.04 * math.sin(t)]


class Plant:
    """One QuadrotorPlant instance driven step by step; time kept as t0 + k*h like the FMU."""

    def __init__(self, unzipdir: str, md, name: str):
        self.md = md
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.name = name
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=unzipdir,
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.callbacks, self.log = capturing_callbacks()
        self.fmu.instantiate(callbacks=self.callbacks)
        self.t0 = 0.0
        self.k = 0
        self.h = 0.0
        self.freed = False

    # -- setup ---------------------------------------------------------------------------------
    def initialize(self, params: dict[str, float] | None = None, inputs: list[float] | None = None, start: float = 0.0):
        self.fmu.setupExperiment(startTime=start)
        if params:
            self.set(**params)
        self.fmu.enterInitializationMode()
        if inputs is not None:
            self.set_inputs(inputs)
        self.fmu.exitInitializationMode()
        self.t0, self.k, self.h = start, 0, 0.0
        return self

    # -- values --------------------------------------------------------------------------------
    def set(self, **values: float):
        self.fmu.setReal([self.vr[n] for n in values], list(values.values()))

    def set_inputs(self, u: list[float]):
        self.fmu.setReal([self.vr[n] for n in INPUTS], list(u))

    def get(self, names: list[str]) -> np.ndarray:
        return np.array(self.fmu.getReal([self.vr[n] for n in names]))

    def states(self) -> np.ndarray:
        return self.get(STATES)

    # -- time ----------------------------------------------------------------------------------
    @property
    def time(self) -> float:
        return self.t0 + self.k * self.h

    def step(self, h: float):
        if h != self.h:
            self.t0, self.k, self.h = self.time, 0, h
        self.fmu.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.k += 1

    def run(self, n: int, h: float, inputs=None, params=None) -> np.ndarray:
        """n steps of size h; inputs(t, params) -> [U1..U4] applied before each step. Returns the
        (n+1) x 12 state history including the starting point."""
        out = [self.states()]
        for _ in range(n):
            if inputs is not None:
                self.set_inputs(inputs(self.time, params))
            self.step(h)
            out.append(self.states())
        return np.array(out)

    def last_successful_time(self) -> float:
        return self.fmu.getRealStatus(fmi2LastSuccessfulTime)

    def errors(self) -> list[LogMessage]:
        return [m for m in self.log if m.status >= 3]

    # -- teardown ------------------------------------------------------------------------------
    def close(self):
        if not self.freed:
            self.freed = True
            self.fmu.freeInstance()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
