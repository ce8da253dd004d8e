#!/usr/bin/env python3
"""The closed loop in model exchange: PumaPlant.fmu's states integrated by
scipy.integrate.solve_ivp (DOP853), PumaController.fmu sampled at its time events, the
plant's stops handled as state events. A small ME master showing what an importing tool
does (fmu/README.md, "Model exchange"); its command line is `puma-me` (or `python -m
pumaftc.masters.model_exchange`):

    puma-me --controller mode=hybrid --plant fault.kind=constant --csv me.csv

Between two events the plant's input is constant and its right-hand side smooth, so the
solver's tolerance alone sets the accuracy; the run matches the co-simulation loop with the
plant's RK4 refined (tests/physics/test_closed_loop.py).
"""

from __future__ import annotations

import argparse
import ctypes
import pathlib
import sys

import numpy as np
from scipy.integrate import solve_ivp

from .cosim import DEFAULT_CONTROLLER, DEFAULT_PLANT, CosimError, FmuHandle, parse_assignments

NJ = 6
Q = [f"q[{i}]" for i in range(1, NJ + 1)]
QD = [f"qd[{i}]" for i in range(1, NJ + 1)]
TAU = [f"tau[{i}]" for i in range(1, NJ + 1)]


class MeInstance:
    """One FMU instantiated for model exchange, with the vectors of the ME interface."""

    def __init__(self, path, name: str):
        self.h = FmuHandle(pathlib.Path(path), name)
        self.h.load(name, model_exchange=True)  # instantiated
        self.fmu = self.h.slave
        md = self.h.description
        self.nx = len(md.derivatives)
        self.nz = md.numberOfEventIndicators

    def _check(self, call, *args):
        try:
            return call(*args)
        except Exception as e:
            msg = self.h.log[-1][2] if self.h.log else str(e)
            raise CosimError(f"{self.h.prefix}: {msg}") from e

    def get(self, names) -> np.ndarray:
        """Real values by name."""
        return np.array(self._check(self.fmu.getReal, self.h.vrs(names)))

    def set(self, names, values) -> None:
        """Sets Real values by name."""
        self._check(self.fmu.setReal, self.h.vrs(names), [float(v) for v in values])

    def _vector(self, fn, n) -> np.ndarray:
        buf = (ctypes.c_double * max(n, 1))()
        self._check(fn, buf, n)
        return np.array(buf[:n])

    def states(self) -> np.ndarray:
        """The continuous states."""
        return self._vector(self.fmu.getContinuousStates, self.nx)

    def derivatives(self) -> np.ndarray:
        """The state derivatives."""
        return self._vector(self.fmu.getDerivatives, self.nx)

    def indicators(self) -> np.ndarray:
        """The event indicators."""
        return self._vector(self.fmu.getEventIndicators, self.nz)

    def set_states(self, x) -> None:
        """Sets the continuous states."""
        self._check(self.fmu.setContinuousStates, (ctypes.c_double * max(self.nx, 1))(*x), self.nx)

    def event_iteration(self) -> float:
        """fmi2NewDiscreteStates until nothing changes; the next time event (inf: none)."""
        for _ in range(100):
            info = self._check(self.fmu.newDiscreteStates)
            if info[1]:
                raise CosimError(f"{self.h.prefix}: the FMU asked to terminate")
            if not info[0]:
                return info[5] if info[4] else np.inf
        raise CosimError(f"{self.h.prefix}: the event iteration did not end in 100 rounds")

    def free(self) -> None:
        """Terminates and frees the instance."""
        try:
            self.fmu.terminate()
        finally:
            self.h.free()


def _past_crossing(rhs, plant, z0, t, x, t_next):
    """(t, x) moved forward by the smallest step (from 1e-12 s, doubling) after which an
    indicator's sign differs from z0, or to t_next."""
    dt = 1e-12 * max(1.0, abs(t))
    t1, x1 = t, x
    while t1 < t_next:
        plant.fmu.setTime(t1)
        plant.set_states(x1)
        if np.any(np.sign(plant.indicators()) != z0):
            break
        t2 = min(t + dt, t_next)
        x1 = solve_ivp(rhs, (t, t2), x, method="RK45", rtol=1e-12, atol=1e-14).y[:, -1]
        t1, dt = t2, dt * 2
    return t1, x1


def closed_loop(
    plant_params: dict | None = None,
    controller_params: dict | None = None,
    t_end: float = 6.0,
    plant_fmu=DEFAULT_PLANT,
    controller_fmu=DEFAULT_CONTROLLER,
    rtol: float = 1e-10,
):
    """Runs the closed loop in model exchange; returns (times of the controller's samples,
    q at those times (rows, 6), the plant's stop events as (t, joint indicator index))."""
    plant, ctrl = MeInstance(plant_fmu, "plant"), MeInstance(controller_fmu, "controller")
    try:
        for m, params in ((plant, plant_params or {}), (ctrl, controller_params or {})):
            m.fmu.setupExperiment(startTime=0.0, stopTime=t_end)
            m.fmu.enterInitializationMode()
            for name, value in params.items():
                m.h.set(name, value)
        ctrl.set(Q + QD, plant.get(Q + QD))
        for m in (plant, ctrl):
            m._check(m.fmu.exitInitializationMode)
        next_ctrl = ctrl.event_iteration()
        plant.set(TAU, ctrl.get(TAU))
        next_plant = plant.event_iteration()
        for m in (plant, ctrl):
            m.fmu.enterContinuousTimeMode()

        def rhs(t, x):
            plant.fmu.setTime(t)
            plant.set_states(x)
            return plant.derivatives()

        last = {}

        def indicators_at(t, x):
            """All indicators at (t, x), read once for the solver's 12 event functions."""
            key = (t, x.tobytes())
            if last.get("key") != key:
                plant.fmu.setTime(t)
                plant.set_states(x)
                last["key"], last["z"] = key, plant.indicators()
            return last["z"]

        def indicator(k):
            def z(t, x):
                return indicators_at(t, x)[k]

            z.terminal = True
            return z

        events = [indicator(k) for k in range(plant.nz)]
        t, x = 0.0, plant.states()
        times, qs, stops = [0.0], [plant.get(Q)], []
        while t < t_end - 1e-12:
            t_next = min(next_ctrl, next_plant, t_end)
            plant.fmu.setTime(t)
            plant.set_states(x)
            z0 = np.sign(plant.indicators())
            last.clear()  # the modes may have changed at the last event
            sol = solve_ivp(rhs, (t, t_next), x, method="DOP853", rtol=rtol, atol=rtol * 1e-2, events=events or None)
            if not sol.success:
                raise CosimError(f"solve_ivp: {sol.message}")
            state_event = sol.status == 1
            t, x = float(sol.t[-1]), sol.y[:, -1]
            if state_event:
                # solve_ivp places the root to its tolerance, possibly a hair before the
                # crossing: the FMU decides its modes from the signs it sees, so step just past.
                t, x = _past_crossing(rhs, plant, z0, t, x, t_next)
                if not np.any(np.sign(plant.indicators()) != z0):
                    state_event = False  # a touch of zero that did not cross
            if not np.isfinite(x).all() or np.abs(x).max() > 1e6:
                raise CosimError(f"the plant's state diverged at t = {t:.6g} s")
            plant.fmu.setTime(t)
            plant.set_states(x)
            step_event, _ = plant.fmu.completedIntegratorStep()
            time_event = t >= next_ctrl - 1e-12 * max(1.0, t)
            if not (state_event or step_event or time_event or t >= next_plant - 1e-12 * max(1.0, t)):
                continue
            if state_event:
                stops += [(t, k) for k, te in enumerate(sol.t_events) if len(te)]
            for m in (plant, ctrl) if time_event else (plant,):
                m.fmu.enterEventMode()
            if time_event:
                ctrl.fmu.setTime(t)
                ctrl.set(Q + QD, plant.get(Q + QD))
                next_ctrl = ctrl.event_iteration()
                plant.set(TAU, ctrl.get(TAU))
            next_plant = plant.event_iteration()
            x = plant.states()
            for m in (plant, ctrl) if time_event else (plant,):
                m.fmu.enterContinuousTimeMode()
            if time_event:
                times.append(t)
                qs.append(plant.get(Q))
        return np.array(times), np.array(qs), stops
    finally:
        plant.free()
        ctrl.free()


def main(argv=None) -> int:
    """The command line (`puma-me`): 0 ok, 1 an FMU call or the solver failed."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--t-end", type=float, default=6.0)
    ap.add_argument("--rtol", type=float, default=1e-10)
    ap.add_argument("--plant", nargs="*", default=[], metavar="NAME=VALUE")
    ap.add_argument("--controller", nargs="*", default=[], metavar="NAME=VALUE")
    ap.add_argument("--csv", help="write t, q[1..6] at every controller sample")
    args = ap.parse_args(argv)
    try:
        t, q, stops = closed_loop(
            parse_assignments(args.plant), parse_assignments(args.controller), t_end=args.t_end, rtol=args.rtol
        )
    except CosimError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    if args.csv:
        np.savetxt(args.csv, np.column_stack([t, q]), delimiter=",", header="time," + ",".join(Q), comments="")
    print(f"{len(t)} samples to t = {t[-1]:g} s, {len(stops)} stop events; q(t_end) = {np.round(q[-1], 6).tolist()}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
