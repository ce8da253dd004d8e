"""Outputs computed when read (PumaPlant's `ee`, PumaController's setpoint `q_des`, `qd_des`
and frozen-time poles): in
co-simulation the FMUs compute them only when a master reads them, so that a master that
reads only the coupling (the campaign's) does not pay for them. A master that reads them now
and then, after restoring or deserializing an FMU state, or with telemetry on, must get the
values of a master that reads every output at every step (fmpy, bit for bit)."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from pumaftc.masters.cosim import FmuHandle

H, N = 1e-3, 1200
JOINTS = range(1, 7)
STATE = [f"q[{i}]" for i in JOINTS] + [f"qd[{i}]" for i in JOINTS]
TAU = [f"tau[{i}]" for i in JOINTS]
EE = [f"ee[{i}]" for i in range(1, 4)]
SETPOINT = [f"{g}[{i}]" for g in ("q_des", "qd_des") for i in JOINTS]
FROZEN = [f"pole_frozen_{p}[{k}]" for p in ("re", "im") for k in range(1, 13)]
# A fault and a frozen_period that is not a multiple of the reads' spacing.
PLANT = {"fault.kind": "constant", "fault.joint": 2, "fault.amplitude": 40.0, "fault.t_on": 0.3}
CONTROLLER = {"mode": "pid", "preset": "tuned", "frozen_period": 0.05}


class Loop:
    """The two FMUs through fmpy, coupled at every step as every master of the project does."""

    def __init__(self, fmus, telemetry: str = ""):
        self.plant = FmuHandle(pathlib.Path(fmus[0]), "plant")
        self.ctrl = FmuHandle(pathlib.Path(fmus[1]), "controller")
        self.plant.load("plant")
        self.ctrl.load("controller")
        for h in (self.plant, self.ctrl):
            h.slave.setupExperiment(startTime=0.0, stopTime=N * H)
            h.slave.enterInitializationMode()
            if telemetry:
                h.set("telemetry", telemetry)
        for name, value in PLANT.items():
            self.plant.set(name, value)
        for name, value in CONTROLLER.items():
            self.ctrl.set(name, value)
        self.p_state, self.c_in = self.plant.vrs(STATE), self.ctrl.vrs(STATE)
        self.c_tau, self.p_tau = self.ctrl.vrs(TAU), self.plant.vrs(TAU)
        self.ee, self.ctrl_on_demand = self.plant.vrs(EE), self.ctrl.vrs(SETPOINT + FROZEN)
        self.ctrl.slave.setReal(self.c_in, self.plant.slave.getReal(self.p_state))
        for h in (self.plant, self.ctrl):
            h.slave.exitInitializationMode()

    def couple(self):
        self.ctrl.slave.setReal(self.c_in, self.plant.slave.getReal(self.p_state))
        self.plant.slave.setReal(self.p_tau, self.ctrl.slave.getReal(self.c_tau))

    def on_demand(self):
        """ee, the setpoint and the frozen-time poles now."""
        return np.array(self.plant.slave.getReal(self.ee) + self.ctrl.slave.getReal(self.ctrl_on_demand))

    def step(self, k):
        for h in (self.plant, self.ctrl):
            h.slave.doStep(currentCommunicationPoint=k * H, communicationStepSize=H)

    def states(self):
        return [h.slave.getFMUstate() for h in (self.plant, self.ctrl)]

    def restore(self, states):
        for h, s in zip((self.plant, self.ctrl), states, strict=True):
            h.slave.setFMUstate(s)

    def free(self):
        for h in (self.plant, self.ctrl):
            h.free()


def _eager(fmus):
    """Every on-demand output read at every point: (N + 1) rows."""
    loop = Loop(fmus)
    try:
        rows = []
        for k in range(N + 1):
            loop.couple()
            rows.append(loop.on_demand())
            if k < N:
                loop.step(k)
        return np.array(rows)
    finally:
        loop.free()


@pytest.fixture(scope="module")
def eager(fmus):
    return _eager(fmus)


def test_the_outputs_move_so_the_comparison_can_fail(eager):
    """The reference changes: ee with the arm, the setpoint with the trajectory, the frozen
    poles at each multiple of 0.05 s."""
    assert np.ptp(eager[:, :3], axis=0).min() > 1e-3
    assert np.all(np.diff(eager[1:, 3:9], axis=0) != 0)  # q_des moves at every point (t > 0)
    changes = np.flatnonzero(np.any(np.diff(eager[:, 15:], axis=0) != 0, axis=1)) + 1
    assert len(changes) == N // 50, changes
    assert np.array_equal(changes, np.arange(50, N + 1, 50))


@pytest.mark.parametrize("every", [7, 50, 173])
def test_reading_now_and_then_gives_the_values_of_reading_every_step(fmus, eager, every):
    """Reads every `every` points only (none in between, across the frozen poles' refreshes):
    each read equals the every-step read of the same point."""
    loop = Loop(fmus)
    try:
        for k in range(N + 1):
            loop.couple()
            if k % every == 0 or k == N:
                assert np.array_equal(loop.on_demand(), eager[k]), k
            if k < N:
                loop.step(k)
    finally:
        loop.free()


def test_after_a_restored_state_the_values_are_those_of_the_restored_point(fmus, eager):
    """fmi2GetFMUstate at a point whose frozen poles are due but unread, steps on (reading
    nothing), fmi2SetFMUstate back: the reads there and from there on are those of the
    every-step run; and a state rebuilt from its bytes (fmi2DeSerializeFMUstate, as the
    campaign's shared prefix does) gives them too."""
    loop = Loop(fmus)
    try:
        saved_at = 400  # after the step from 0.399 s to 0.4 s: the poles refreshed there are due
        for k in range(saved_at):
            loop.couple()
            loop.step(k)
        states = loop.states()
        blobs = [h.slave.serializeFMUstate(s) for h, s in zip((loop.plant, loop.ctrl), states, strict=True)]
        for k in range(saved_at, 777):
            loop.couple()
            loop.step(k)
        loop.restore(states)
        assert np.array_equal(loop.on_demand(), eager[saved_at])
        for k in range(saved_at, 650):
            loop.couple()
            loop.step(k)
        for h, blob in zip((loop.plant, loop.ctrl), blobs, strict=True):
            h.slave.setFMUstate(h.slave.deSerializeFMUstate(blob))
        for k in range(saved_at, N + 1):
            loop.couple()
            if k % 97 == 0 or k == saved_at:
                assert np.array_equal(loop.on_demand(), eager[k]), k
            if k < N:
                loop.step(k)
    finally:
        loop.free()


def test_telemetry_on_changes_no_value(fmus, eager):
    """With telemetry on (every frame carries every output, so they are computed at each
    step; nobody listens here) the sparse reads are the same."""
    loop = Loop(fmus, telemetry="127.0.0.1:1")
    try:
        for k in range(N + 1):
            loop.couple()
            if k % 61 == 0:
                assert np.array_equal(loop.on_demand(), eager[k]), k
            if k < N:
                loop.step(k)
        for h in (loop.plant, loop.ctrl):
            h.slave.terminate()
    finally:
        loop.free()
