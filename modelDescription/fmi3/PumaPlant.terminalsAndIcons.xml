<?xml version="1.0" encoding="UTF-8"?>
<fmiTerminalsAndIcons fmiVersion="3.0">
  <Terminals>
    <Terminal name="joints" matchingRule="plug" description="The arm's joints: the measured angles and velocities out, the commanded torques in (PumaController's terminal of the same name)">
      <TerminalMemberVariable variableName="q" memberName="q" variableKind="signal"/>
      <TerminalMemberVariable variableName="qd" memberName="qd" variableKind="signal"/>
      <TerminalMemberVariable variableName="tau" memberName="tau" variableKind="signal"/>
    </Terminal>
  </Terminals>
</fmiTerminalsAndIcons>
