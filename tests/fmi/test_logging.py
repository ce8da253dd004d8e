"""The FMUs' debug logging: categories chosen with fmi2SetDebugLogging, unknown ones refused."""

from __future__ import annotations

from tests.support import fmi_raw
from tests.support.fmi_raw import ERROR, OK

Q = [f"q[{i}]" for i in range(1, 7)]
QD = [f"qd[{i}]" for i in range(1, 7)]
TAU = [f"tau[{i}]" for i in range(1, 7)]
DER_Q = [f"der(q[{i}])" for i in range(1, 7)]
DER_QD = [f"der(qd[{i}])" for i in range(1, 7)]


def test_debug_logging_categories(plant_fmu):
    inst = plant_fmu.instance(logging_on=False)
    assert inst.init({"fault.kind": "constant"}) == OK
    cats = (fmi_raw.C.c_char_p * 1)(b"logEvents")
    assert inst.L.fmi2SetDebugLogging(inst.c, 1, 1, cats) == OK
    inst.set_reals(TAU, [0.0, 300.0, 0.0, 0.0, 0.0, 0.0])
    for k in range(1600):
        assert inst.step(k * 1e-3, 1e-3) == OK
    events = [m for _, c, m in inst.log if c == "logEvents"]
    assert any("saturates" in m for m in events) and any("fault on joint 2 starts" in m for m in events), events
    assert not any(c == "logFmiCall" for _, c, _ in inst.log)
    unknown = (fmi_raw.C.c_char_p * 1)(b"logNoSuchThing")
    assert inst.L.fmi2SetDebugLogging(inst.c, 1, 1, unknown) == ERROR
    assert "logNoSuchThing" in inst.messages()
    inst.free()
