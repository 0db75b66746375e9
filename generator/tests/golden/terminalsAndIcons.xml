<?xml version="1.0" encoding="UTF-8"?>
<fmiTerminalsAndIcons fmiVersion="3.0">
  <Terminals>
    <Terminal name="brake_port" matchingRule="plug" terminalKind="_bpsv.HydraulicTransmissionLine" description="hydraulic port at the brake end of the brake line (load = port): the brake answers p = c - Zc*q, Zc and the delay T are brake_port.Zc and brake_port.T">
      <TerminalMemberVariable variableName="brake_port.p" memberName="p" variableKind="signal"/>
      <TerminalMemberVariable variableName="brake_port.q" memberName="q" variableKind="inflow"/>
      <TerminalMemberVariable variableName="brake_port.c" memberName="c" variableKind="signal"/>
    </Terminal>
    <Terminal name="torque_motor" matchingRule="plug" terminalKind="_bpsv.ControlCurrent" description="the servo amplifier&apos;s control current into the torque-motor coils">
      <TerminalMemberVariable variableName="current" memberName="i" variableKind="signal"/>
    </Terminal>
    <Terminal name="supply" matchingRule="plug" terminalKind="_bpsv.PressureSource" description="the hydraulic supply at port P (ideal pressure source)">
      <TerminalMemberVariable variableName="p_supply" memberName="p" variableKind="signal"/>
      <TerminalMemberVariable variableName="Q_supply" memberName="q" variableKind="outflow"/>
    </Terminal>
    <Terminal name="piston" matchingRule="plug" terminalKind="_bpsv.TranslationalForce" description="the rig&apos;s brake piston (load = rig): the force of a coupled brake model against its stroke, and the piston&apos;s motion">
      <TerminalMemberVariable variableName="F_load" memberName="f" variableKind="signal"/>
      <TerminalMemberVariable variableName="y_piston" memberName="s" variableKind="signal"/>
      <TerminalMemberVariable variableName="v_piston" memberName="v" variableKind="signal"/>
    </Terminal>
  </Terminals>
</fmiTerminalsAndIcons>
