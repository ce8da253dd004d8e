"""A foreign controller's wiring from an SSP file's connections (`wiring = "system.ssp"` in a
campaign or scenario file): the same Wiring as the [wiring] table, the same checks, and an
error naming the file, the connection and the variable. The SSPs are written here and
validated against the SSP 1.0 schema by fmpy's reader (an independent one)."""

from __future__ import annotations

import zipfile

import pytest
from fmpy.ssp.ssd import read_ssd

from pumaftc import campaign, paths, study, wiring
from tests.support.foreign import WIRINGS

SSD_NS = (
    'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
    'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"'
)
J = range(1, 7)


def _ssd(plant="plant", controller="controller", plant_source="resources/PumaPlant.fmu", ctrl_source=None, edit=None):
    """An SSD of the plant and PidDeg connected as WIRINGS["PidDeg"] says: the plant's q, qd to
    theta, omega (rad -> deg by SSP's unit conversion), the system's reference connectors to
    theta_ref, omega_ref, u to tau. `edit(connections)` changes the connection list
    [(start element or None, start connector, end element, end connector, extra XML attributes)]."""
    conns = []
    for j in J:
        conns.append((plant, f"q[{j}]", controller, f"theta[{j}]", ""))
        conns.append((plant, f"qd[{j}]", controller, f"omega[{j}]", ""))
        conns.append((None, f"reference.q[{j}]", controller, f"theta_ref[{j}]", ""))
        conns.append((None, f"reference.qd[{j}]", controller, f"omega_ref[{j}]", ""))
        conns.append((controller, f"u[{j}]", plant, f"tau[{j}]", ""))
    if edit is not None:
        conns = edit(conns)

    def connector(name, kind):
        return f'<ssd:Connector name="{name}" kind="{kind}"><ssc:Real/></ssd:Connector>'

    system_connectors = "".join(connector(f"reference.{s}[{j}]", "input") for s in ("q", "qd") for j in J)
    plant_connectors = "".join(
        [connector(f"tau[{j}]", "input") for j in J]
        + [connector(f"{s}[{j}]", "output") for s in ("q", "qd") for j in J]
    )
    ctrl_connectors = "".join(
        [connector(f"{s}[{j}]", "input") for s in ("theta", "omega", "theta_ref", "omega_ref") for j in J]
        + [connector(f"u[{j}]", "output") for j in J]
    )
    lines = []
    for start, sc, end, ec, extra in conns:
        start_attr = f'startElement="{start}" ' if start is not None else ""
        lines.append(
            f'<ssd:Connection {start_attr}startConnector="{sc}" endElement="{end}" endConnector="{ec}"{extra}/>'
        )
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="Mine" {SSD_NS}>
  <ssd:System name="Loop">
    <ssd:Connectors>{system_connectors}</ssd:Connectors>
    <ssd:Elements>
      <ssd:Component name="{plant}" source="{plant_source}">
        <ssd:Connectors>{plant_connectors}</ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="{controller}" source="{ctrl_source or "resources/PidDeg.fmu"}">
        <ssd:Connectors>{ctrl_connectors}</ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>{"".join(lines)}</ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"""


def _ssp(tmp_path, name="system.ssp", fmus=None, **kw):
    """The SSD packed as an .ssp with the two FMUs, validated by fmpy's SSP reader."""
    path = tmp_path / name
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", _ssd(**kw))
        for src, fmu in (fmus or {}).items():
            z.write(fmu, src)
    read_ssd(str(path), validate=True)  # raises on a file that is not SSP 1.0
    return path


@pytest.fixture(scope="module")
def pid_deg(fmus, foreign_fmus):
    return foreign_fmus["PidDeg"]


def _campaign(tmp_path, fmu, wiring_line: str):
    f = tmp_path / "c.toml"
    f.write_text(f'{wiring_line}\n[campaign]\ncontroller = "{fmu}"\n[axes]\n"plant.fault.joint" = [2]\n')
    return f


def test_an_ssp_file_gives_the_wiring_of_the_table(pid_deg, tmp_path):
    table = wiring.load(WIRINGS["PidDeg"], paths.PLANT_FMU, pid_deg, "t.toml")
    ssp = _ssp(tmp_path, fmus={"resources/PumaPlant.fmu": paths.PLANT_FMU, "resources/PidDeg.fmu": pid_deg})
    # fmpy reads the connections we read (an independent reader of the same file).
    assert len(read_ssd(str(ssp)).system.connections) == 30
    by_ssp = wiring.load(ssp.name, paths.PLANT_FMU, pid_deg, tmp_path / "t.toml")
    assert set(by_ssp.links) == set(table.links) and len(by_ssp.links) == 30
    # Through a campaign file and a scenario file: the same resolved wiring as the table's.
    c = campaign.load(_campaign(tmp_path, pid_deg, 'wiring = "system.ssp"'), paths.PLANT_FMU, paths.CONTROLLER_FMU)
    assert set(c.foreign[str(pid_deg)].links) == set(table.links)
    s = tmp_path / "s.toml"
    s.write_text(f'wiring = "system.ssp"\n[study]\nname = "s"\n[[scenario]]\nname = "mine"\ncontroller = "{pid_deg}"\n')
    (sc,) = study.load_study(s).scenarios
    assert set(wiring.Wiring.from_json(sc.wiring).links) == set(table.links)


def test_components_by_declared_names_in_a_bare_ssd(pid_deg, tmp_path):
    """Components named otherwise, whose sources are not the campaign's archives: the file
    declares which is which; without that, an error says how."""
    ssd = tmp_path / "loop.ssd"
    ssd.write_text(_ssd(plant="Arm", controller="Ctl", plant_source="arm.fmu", ctrl_source="ctl.fmu"))
    table = wiring.load(WIRINGS["PidDeg"], paths.PLANT_FMU, pid_deg, "t.toml")
    w = wiring.load(
        {"ssp": "loop.ssd", "plant": "Arm", "controller": "Ctl"}, paths.PLANT_FMU, pid_deg, tmp_path / "t.toml"
    )
    assert set(w.links) == set(table.links)
    with pytest.raises(wiring.WiringError) as e:
        wiring.load("loop.ssd", paths.PLANT_FMU, pid_deg, tmp_path / "t.toml")
    assert "no component references PumaPlant.fmu and none is named 'plant'" in str(e.value)
    assert 'wiring = { ssp = "…", plant = "<component>" }' in str(e.value)


def _replace(conns, old_end_connector, new):
    return [new(c) if c[3] == old_end_connector else c for c in conns]


BAD = {
    "unknown variable": (
        lambda cs: _replace(cs, "theta[3]", lambda c: (*c[:3], "thetta[3]", c[4])),
        "Connection plant.q[3] -> controller.thetta[3]: PidDeg has no variable 'thetta[3]'",
    ),
    "into an output": (
        lambda cs: _replace(cs, "theta[1]", lambda c: (c[2], "theta[1]", c[0], "q[1]", "")),
        "Connection controller.theta[1] -> plant.q[1]: plant.q[1] is a Real output, not a Real input",
    ),
    "unit mismatch": (
        lambda cs: _replace(cs, "theta[2]", lambda c: (*c[:4], ' suppressUnitConversion="true"')),
        "Connection plant.q[2] -> controller.theta[2]: unit mismatch: plant.q[2] is in rad, "
        'controller.theta[2] in deg; drop suppressUnitConversion="true"',
    ),
    "incompatible units": (
        lambda cs: _replace(cs, "theta[2]", lambda c: (c[0], "tau_applied[2]", *c[2:])),
        "Connection plant.tau_applied[2] -> controller.theta[2]: cannot convert plant.tau_applied[2] (N.m) to "
        "controller.theta[2] (deg): different base units",
    ),
    "unconnected input": (
        lambda cs: [c for c in cs if c[3] != "omega_ref[4]"],
        "system.ssp: the controller input omega_ref[4] (PidDeg, deg/s) is not connected; add a Connection for it",
    ),
}


@pytest.mark.parametrize("case", list(BAD))
def test_a_bad_connection_names_the_file_the_connection_and_the_variable(pid_deg, tmp_path, case):
    edit, words = BAD[case]
    _ssp(tmp_path, edit=edit)
    f = _campaign(tmp_path, pid_deg, 'wiring = "system.ssp"')
    with pytest.raises(campaign.CampaignError) as by_campaign:
        campaign.load(f, paths.PLANT_FMU, paths.CONTROLLER_FMU)
    msg = str(by_campaign.value)
    assert msg.startswith(f"{f}: wiring: {tmp_path / 'system.ssp'}: ") and words in msg and "\n" not in msg, msg
    # A scenario file with the same SSP: the same error.
    s = tmp_path / "s.toml"
    s.write_text(f'wiring = "system.ssp"\n[study]\nname = "s"\n[[scenario]]\nname = "mine"\ncontroller = "{pid_deg}"\n')
    with pytest.raises(wiring.WiringError) as by_study:
        study.load_study(s)
    assert str(by_study.value) == msg.replace(str(f), str(s))


def test_a_linear_transformation_is_the_declared_conversion(pid_deg, tmp_path):
    def edit(conns):
        out = [c for c in conns if c[3] != "theta[1]"]
        return out

    ssd = _ssd(edit=edit).replace(
        "<ssd:Connections>",
        '<ssd:Connections><ssd:Connection startElement="plant" startConnector="q[1]" endElement="controller" '
        'endConnector="theta[1]"><ssc:LinearTransformation factor="2.5" offset="-1.0"/></ssd:Connection>',
    )
    path = tmp_path / "lt.ssp"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
    read_ssd(str(path), validate=True)
    w = wiring.load("lt.ssp", paths.PLANT_FMU, pid_deg, tmp_path / "t.toml")
    (link,) = [x for x in w.links if x.to == "controller.theta[1]"]
    assert (link.source, link.factor, link.offset) == ("plant.q[1]", 2.5, -1.0)


def test_a_missing_or_broken_ssp_is_an_error_naming_it(pid_deg, tmp_path):
    f = _campaign(tmp_path, pid_deg, 'wiring = "nowhere.ssp"')
    with pytest.raises(campaign.CampaignError, match=r"c\.toml: wiring: nowhere\.ssp does not exist"):
        campaign.load(f, paths.PLANT_FMU, paths.CONTROLLER_FMU)
    (tmp_path / "broken.ssp").write_bytes(b"not a zip")
    f = _campaign(tmp_path, pid_deg, 'wiring = "broken.ssp"')
    with pytest.raises(campaign.CampaignError, match="is not an SSP archive or .ssd file"):
        campaign.load(f, paths.PLANT_FMU, paths.CONTROLLER_FMU)
