"""FMU states: save, restore and serialization reproduce a closed loop bit for bit; corrupt
bytes are refused."""

from __future__ import annotations

from tests.support.fmi_raw import ERROR, OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


def _closed_loop(plant, ctrl, t0_step, steps, h=1e-3):
    """Runs the two raw instances connected; returns the plant state at each point."""
    rows = []
    for k in range(t0_step, t0_step + steps):
        _, state = plant.get_real(Q + QD)
        ctrl.set_reals(Q + QD, state)
        _, tau = ctrl.get_real(TAU)
        plant.set_reals(TAU, tau)
        rows.append(state + tau)
        assert plant.step(k * h, h) == OK and ctrl.step(k * h, h) == OK, plant.messages() + ctrl.messages()
    return rows


def test_fmu_state_save_restore_and_serialization_reproduce_a_run_bit_for_bit(plant_fmu, controller_fmu):
    plant, ctrl = plant_fmu.instance("p"), controller_fmu.instance("c")
    assert plant.init({"fault.kind": "constant"}) == OK
    assert ctrl.init({"mode": "hybrid"}) == OK
    _closed_loop(plant, ctrl, 0, 1400)  # into the fault window at 1.5 s
    s, ps = plant.get_state()
    s2, cs = ctrl.get_state()
    assert s == OK and s2 == OK
    first = _closed_loop(plant, ctrl, 1400, 600)
    assert plant.set_state(ps) == OK and ctrl.set_state(cs) == OK
    again = _closed_loop(plant, ctrl, 1400, 600)
    assert again == first  # exact float equality, every value
    # Serialized states, deserialized into fresh instances, continue identically.
    ok1, pbytes = plant.serialize(ps)
    ok2, cbytes = ctrl.serialize(cs)
    assert ok1 == OK and ok2 == OK and len(pbytes) > 100
    plant2, ctrl2 = plant_fmu.instance("p2"), controller_fmu.instance("c2")
    assert plant2.init() == OK and ctrl2.init() == OK  # other parameters: the bytes carry them
    s1, p2 = plant2.deserialize(pbytes)
    s2, c2 = ctrl2.deserialize(cbytes)
    assert s1 == OK and s2 == OK, plant2.messages() + ctrl2.messages()
    assert plant2.set_state(p2) == OK and ctrl2.set_state(c2) == OK
    assert _closed_loop(plant2, ctrl2, 1400, 600) == first
    # Corrupt bytes are refused with a reason.
    s, _ = plant2.deserialize(pbytes[:50])
    assert s == ERROR and "truncated" in plant2.messages()
    for inst, st in ((plant, ps), (ctrl, cs), (plant2, p2), (ctrl2, c2)):
        assert inst.free_state(st) == OK
        inst.free()
