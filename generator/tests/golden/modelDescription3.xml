<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="BrakePressureServoValve" instantiationToken="{9aa4f3ff-3550-c011-b45b-add31ae566b8}" description="Two-stage jet-pipe brake pressure servo valve (TSBPSV) with brake actuator, brake and return lines and DBD relief valve (Zhang et al., Processes 2021, 9, 979)" version="0.1.0" generationTool="brake-pressure-servo-valve build.rs" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="BrakePressureServoValve" needsCompletedIntegratorStep="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true"/>
  <CoSimulation modelIdentifier="BrakePressureServoValve" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="1" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" hasEventMode="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
    </Unit>
    <Unit name="A">
      <BaseUnit A="1"/>
      <DisplayUnit name="mA" factor="1000"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m.s/rad">
      <BaseUnit kg="1" m="2" s="-1" rad="-1"/>
    </Unit>
    <Unit name="N.m/A">
      <BaseUnit kg="1" m="2" s="-2" A="-1"/>
    </Unit>
    <Unit name="N.m/rad">
      <BaseUnit kg="1" m="2" s="-2" rad="-1"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="N/(m.Pa)">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="MPa" factor="1e-6"/>
    </Unit>
    <Unit name="Pa.s/m3">
      <BaseUnit kg="1" m="-4" s="-1"/>
    </Unit>
    <Unit name="Pa/s">
      <BaseUnit kg="1" m="-1" s="-3"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
      <DisplayUnit name="mm" factor="1000"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="m2">
      <BaseUnit m="2"/>
    </Unit>
    <Unit name="m2/s">
      <BaseUnit m="2" s="-1"/>
    </Unit>
    <Unit name="m3">
      <BaseUnit m="3"/>
    </Unit>
    <Unit name="m3/(s.Pa)">
      <BaseUnit kg="-1" m="4" s="1"/>
    </Unit>
    <Unit name="m3/s">
      <BaseUnit m="3" s="-1"/>
      <DisplayUnit name="L/min" factor="60000"/>
    </Unit>
    <Unit name="m3/s2">
      <BaseUnit m="3" s="-2"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
      <DisplayUnit name="ms" factor="1000"/>
    </Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <EnumerationType name="ValveType" description="Which power stage is simulated">
      <Item name="TSBPSV" value="1" description="two-stage valve with feedback channels at both spool ends (Eq 5)"/>
      <Item name="prototype" value="2" description="prototype valve with feedback spring, no end feedback channels (Eq 17)"/>
    </EnumerationType>
    <EnumerationType name="LoadType" description="What is at the far end of the brake line">
      <Item name="rig" value="1" description="the paper&apos;s test rig: the brake actuator (Eq 8-9) at the end of the lumped brake line, F_load the force of a coupled brake model on its piston"/>
      <Item name="port" value="2" description="a hydraulic port: the brake line is a transmission line (delay brake_port.T, impedance brake_port.Zc) ending at the importer&apos;s brake model, which answers p = c - Zc*q"/>
    </EnumerationType>
    <EnumerationType name="CommunicationPoints" description="How the integrator treats a communication point at which the inputs go on as they were">
      <Item name="interpolate" value="1" description="step past it at the size the error control chooses and report it from the dense output (order 3)"/>
      <Item name="land" value="2" description="shorten a step to end exactly on it"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="a handful of messages per run: the experiment (start, stop, tolerance), state machine transitions, tunable parameters changed between steps, FMU states restored"/>
    <Category name="logCalls" description="verbose: every call that succeeded, with its arguments and values, one message per call"/>
    <Category name="logStatusWarning" description="calls that returned fmi3Warning"/>
    <Category name="logStatusDiscard" description="calls that returned fmi3Discard (for example an integrator failure)"/>
    <Category name="logStatusError" description="calls that returned fmi3Error"/>
    <Category name="logStatusFatal" description="calls that returned fmi3Fatal"/>
    <Category name="logAll" description="all of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-6" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="252" causality="independent" variability="continuous" description="simulation time"/>
    <Float64 name="current" valueReference="0" description="torque-motor control current (Eq 1)" causality="input" variability="continuous" unit="A" displayUnit="mA" min="-1" max="1" nominal="0.04" start="0"/>
    <Float64 name="p_supply" valueReference="1" description="supply pressure at port P (ideal source, Table 3)" causality="input" variability="continuous" unit="Pa" displayUnit="MPa" min="0" max="35000000" nominal="15000000" start="15000000"/>
    <Float64 name="F_load" valueReference="2" description="external force on the brake piston against its stroke (Eq 9), from a coupled brake model" causality="input" variability="continuous" unit="N" nominal="1000" start="0"/>
    <Float64 name="p_brake" valueReference="3" description="brake actuator chamber pressure (Eq 8)" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="10000000"/>
    <Float64 name="p_port_B" valueReference="4" description="pressure at the valve&apos;s brake port B (valve end of the brake line)" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="10000000"/>
    <Float64 name="p_return" valueReference="5" description="return pressure at the valve&apos;s port H (Eq 5 feedback channel)" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1000000"/>
    <Float64 name="p_relief" valueReference="6" description="pressure at the relief valve inlet (Eq 10)" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1000000"/>
    <Float64 name="p_pilot" valueReference="7" description="jet-pipe amplifier load pressure pL (Eq 4)" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="10000000"/>
    <Float64 name="x_spool" valueReference="8" description="power-spool displacement xv, positive opens P1 to B (Eq 5)" causality="output" variability="continuous" unit="m" displayUnit="mm" nominal="0.0001"/>
    <Float64 name="theta" valueReference="9" description="armature / jet-pipe deflection angle (Eq 2)" causality="output" variability="continuous" unit="rad" displayUnit="deg" nominal="0.001"/>
    <Float64 name="y_piston" valueReference="10" description="brake piston displacement (Eq 9)" causality="output" variability="continuous" unit="m" displayUnit="mm" nominal="0.01"/>
    <Float64 name="v_piston" valueReference="11" description="brake piston velocity (Eq 9)" causality="output" variability="continuous" unit="m/s" nominal="0.1"/>
    <Float64 name="Q_brake" valueReference="12" description="load flow QL through the metering edges into port B, positive from P1 (Eq 7)" causality="output" variability="continuous" unit="m3/s" displayUnit="L/min" nominal="0.0001"/>
    <Float64 name="Q_relief" valueReference="13" description="flow through the relief valve cone to tank (Eq 10)" causality="output" variability="continuous" unit="m3/s" displayUnit="L/min" nominal="1e-5"/>
    <Float64 name="x_relief" valueReference="14" description="relief valve cone lift xj (Eq 13)" causality="output" variability="continuous" unit="m" displayUnit="mm" nominal="0.0001"/>
    <Float64 name="Q_supply" valueReference="15" description="flow drawn from the supply: jet nozzle, metering edge P1-B and leakage" causality="output" variability="continuous" unit="m3/s" displayUnit="L/min" nominal="0.0001"/>
    <Enumeration name="valve" valueReference="16" description="power stage: 1 = TSBPSV (Eq 5), 2 = prototype (Eq 17)" causality="parameter" variability="fixed" declaredType="ValveType" start="1"/>
    <Float64 name="oil.rho" valueReference="17" description="oil density" causality="parameter" variability="fixed" unit="kg/m3" min="500" max="1200" start="850"/>
    <Float64 name="oil.beta" valueReference="18" description="bulk modulus of the air-free liquid (beta in Eq 4, 8, 10, 12; with entrained air the effective bulk modulus falls at low pressure, validation/MODEL.md)" causality="parameter" variability="fixed" unit="Pa" min="100000000" max="3000000000" start="1700000000"/>
    <Float64 name="oil.nu" valueReference="19" description="kinematic viscosity; mu = rho*nu in Eq 15 and the line friction" causality="parameter" variability="fixed" unit="m2/s" min="1e-7" max="0.001" start="1.4e-5"/>
    <Float64 name="oil.air_fraction" valueReference="20" description="volume fraction of entrained air in the oil at atmospheric pressure; its bubbles set the compliance at low pressure (0: the constant bulk modulus beta)" causality="parameter" variability="fixed" unit="1" min="0" max="0.2" start="0.005"/>
    <Float64 name="oil.polytropic_index" valueReference="21" description="polytropic index n of the entrained air: bubble volume proportional to (partial air pressure)^(-1/n)" causality="parameter" variability="fixed" unit="1" min="1" max="1.4" start="1"/>
    <Float64 name="oil.p_atm" valueReference="22" description="absolute pressure of the gauge reference: absolute pressure = gauge pressure + p_atm" causality="parameter" variability="fixed" unit="Pa" min="10000" max="1000000" start="101325"/>
    <Float64 name="oil.p_vapour" valueReference="23" description="absolute vapour pressure of the oil: the bubbles hold vapour at p_vapour and grow without bound as the pressure falls to it (column separation)" causality="parameter" variability="fixed" unit="Pa" min="0" max="50000" start="1000"/>
    <Float64 name="torque_motor.Kt" valueReference="24" description="electromagnetic torque coefficient (Eq 1)" causality="parameter" variability="fixed" unit="N.m/A" min="0" start="0.9"/>
    <Float64 name="torque_motor.Ja" valueReference="25" description="moment of inertia of the armature / jet-pipe assembly (Eq 2)" causality="parameter" variability="fixed" unit="kg.m2" min="1e-9" max="0.001" start="5.5e-7"/>
    <Float64 name="torque_motor.Ba" valueReference="26" description="viscous damping of the armature (Eq 2)" causality="parameter" variability="fixed" unit="N.m.s/rad" min="0" max="1" start="0.005"/>
    <Float64 name="torque_motor.Ka" valueReference="27" description="spring-tube stiffness (Eq 2)" causality="parameter" variability="fixed" unit="N.m/rad" min="0" max="1000" start="21.5"/>
    <Float64 name="torque_motor.Km" valueReference="28" description="magnetic spring stiffness (Eq 1); Ka - Km must stay positive" causality="parameter" variability="fixed" unit="N.m/rad" min="0" max="1000" start="13.1"/>
    <Float64 name="torque_motor.i_max" valueReference="29" description="rated current; beyond it the magnetic circuit saturates smoothly" causality="parameter" variability="fixed" unit="A" min="0.001" max="1" start="0.05"/>
    <Float64 name="torque_motor.theta_max" valueReference="30" description="angle at which the armature meets the pole pieces (travel stop)" causality="parameter" variability="fixed" unit="rad" min="0.0001" max="0.1" start="0.01"/>
    <Float64 name="jet_pipe.kq" valueReference="31" description="flow gain of the jet-pipe amplifier per unit jet displacement at p_ref (Eq 3)" causality="parameter" variability="fixed" unit="m2/s" min="0" max="10" start="0.02"/>
    <Float64 name="jet_pipe.kc" valueReference="32" description="flow-pressure coefficient of the jet-pipe amplifier at p_ref (Eq 3)" causality="parameter" variability="fixed" unit="m3/(s.Pa)" min="1e-16" max="1e-9" start="6e-13"/>
    <Float64 name="jet_pipe.r" valueReference="33" description="jet-pipe length from the pivot to the nozzle (Eq 3)" causality="parameter" variability="fixed" unit="m" min="0.001" max="0.2" start="0.045"/>
    <Float64 name="jet_pipe.Vcv" valueReference="34" description="volume of the receiver / spool end chambers (Eq 4)" causality="parameter" variability="fixed" unit="m3" min="1e-9" max="0.0001" start="1.9e-7"/>
    <Float64 name="jet_pipe.p_ref" valueReference="35" description="reference supply pressure for kq and kc" causality="parameter" variability="fixed" unit="Pa" min="1000000" max="35000000" start="15000000"/>
    <Float64 name="jet_pipe.recovery" valueReference="36" description="largest blocked load pressure as a fraction of supply pressure" causality="parameter" variability="fixed" unit="1" min="0.1" max="1" start="0.8"/>
    <Float64 name="jet_pipe.d_nozzle" valueReference="37" description="jet nozzle diameter (flow Qs of Eq 16)" causality="parameter" variability="fixed" unit="m" min="1e-5" max="0.002" start="0.00025"/>
    <Float64 name="jet_pipe.Cd_nozzle" valueReference="38" description="discharge coefficient of the jet nozzle" causality="parameter" variability="fixed" unit="1" min="0.1" max="1" start="0.8"/>
    <Float64 name="spool.A1" valueReference="39" description="spool end area on which the pilot pressure acts (Eq 4, 5)" causality="parameter" variability="fixed" unit="m2" min="1e-7" max="0.001" start="1.93e-5"/>
    <Float64 name="spool.A2" valueReference="40" description="area of the feedback channels at both spool ends (Eq 5)" causality="parameter" variability="fixed" unit="m2" min="0" max="0.001" start="1.25e-5"/>
    <Float64 name="spool.Mv" valueReference="41" description="mass of the power spool (Eq 5)" causality="parameter" variability="fixed" unit="kg" min="1e-5" max="1" start="0.005"/>
    <Float64 name="spool.Bv" valueReference="42" description="damping coefficient of the power spool (Eq 5)" causality="parameter" variability="fixed" unit="N.s/m" min="0" max="10000" start="30"/>
    <Float64 name="spool.K" valueReference="43" description="spool spring stiffness (Eq 5)" causality="parameter" variability="fixed" unit="N/m" min="0" max="10000000" start="60000"/>
    <Float64 name="spool.x_v0" valueReference="44" description="initial compression of the spool spring (Eq 5)" causality="parameter" variability="fixed" unit="m" min="0" max="0.01" start="0.0001"/>
    <Float64 name="spool.W" valueReference="45" description="area gradient of the metering edges (Eq 6, 7)" causality="parameter" variability="fixed" unit="m" min="0.0001" max="0.1" start="0.0025"/>
    <Float64 name="spool.Cd" valueReference="46" description="discharge coefficient of the metering edges (Eq 6, 7)" causality="parameter" variability="fixed" unit="1" min="0.1" max="1" start="0.61"/>
    <Float64 name="spool.Cv" valueReference="47" description="velocity coefficient of the metering jets (steady flow force)" causality="parameter" variability="fixed" unit="1" min="0.5" max="1" start="0.98"/>
    <Float64 name="spool.jet_angle" valueReference="48" description="angle of the metering jets to the spool axis (steady flow force)" causality="parameter" variability="fixed" unit="rad" min="0" max="1.5708" start="1.204"/>
    <Float64 name="spool.underlap" valueReference="49" description="underlap of each metering edge at null" causality="parameter" variability="fixed" unit="m" min="0" max="0.0001" start="2e-6"/>
    <Float64 name="spool.x_max" valueReference="50" description="spool travel stop, both directions" causality="parameter" variability="fixed" unit="m" min="1e-5" max="0.01" start="0.0008"/>
    <Float64 name="spool.dp_tr" valueReference="51" description="pressure drop below which the metering flow turns laminar (Eq 7 regularised)" causality="parameter" variability="fixed" unit="Pa" min="1" max="1000000" start="50000"/>
    <Float64 name="actuator.Ag" valueReference="52" description="effective piston area of the brake actuator (Eq 8, 9)" causality="parameter" variability="fixed" unit="m2" min="1e-6" max="0.1" start="0.000615"/>
    <Float64 name="actuator.Cb" valueReference="53" description="leakage coefficient of the brake actuator (Eq 8)" causality="parameter" variability="fixed" unit="m3/(s.Pa)" min="0" max="1e-9" start="2.38e-13"/>
    <Float64 name="actuator.Vgb" valueReference="54" description="brake cavity: actuator chamber plus brake line (Eq 8); the line&apos;s own volume is taken out of it" causality="parameter" variability="fixed" unit="m3" min="1e-7" max="0.01" start="0.0002"/>
    <Float64 name="actuator.Mg" valueReference="55" description="moving mass of the actuator piston and load (Eq 9)" causality="parameter" variability="fixed" unit="kg" min="0.001" max="1000" start="13.1"/>
    <Float64 name="actuator.Bg" valueReference="56" description="viscous damping of the actuator piston (Eq 9); tunable" causality="parameter" variability="tunable" unit="N.s/m" min="0" max="1000000" start="50"/>
    <Float64 name="actuator.B_seal" valueReference="57" description="viscous seal friction of the actuator piston, added to Bg in Eq 9; tunable" causality="parameter" variability="tunable" unit="N.s/m" min="0" max="1000000" start="3000"/>
    <Float64 name="actuator.Kg" valueReference="58" description="load spring stiffness on the actuator piston (Eq 9); tunable" causality="parameter" variability="tunable" unit="N/m" min="0" max="1000000000" start="1000000"/>
    <Float64 name="actuator.y_max" valueReference="59" description="piston stroke; end stops at 0 and y_max" causality="parameter" variability="fixed" unit="m" min="0.001" max="1" start="0.03"/>
    <Float64 name="brake_line.d" valueReference="60" description="inner diameter of the brake line" causality="parameter" variability="fixed" unit="m" min="0.001" max="0.05" start="0.006"/>
    <Float64 name="brake_line.L" valueReference="61" description="length of the brake line" causality="parameter" variability="fixed" unit="m" min="0.01" max="100" start="1.5"/>
    <Float64 name="brake_line.V_port" valueReference="62" description="volume at the valve end of the brake line" causality="parameter" variability="fixed" unit="m3" min="1e-8" max="0.0001" start="2e-6"/>
    <Float64 name="return_line.d" valueReference="63" description="inner diameter of the return line" causality="parameter" variability="fixed" unit="m" min="0.001" max="0.05" start="0.006"/>
    <Float64 name="return_line.L" valueReference="64" description="length of the return line" causality="parameter" variability="fixed" unit="m" min="0.01" max="100" start="1.01"/>
    <Float64 name="return_line.V_port" valueReference="65" description="volume at the valve end of the return line" causality="parameter" variability="fixed" unit="m3" min="1e-8" max="0.0001" start="2e-6"/>
    <Float64 name="relief_valve.p_set" valueReference="66" description="return back pressure held at the quiescent flow; sets the spring preload x_j0; tunable (the preload is recomputed)" causality="parameter" variability="tunable" unit="Pa" min="10000" max="5000000" start="600000"/>
    <Float64 name="relief_valve.D" valueReference="67" description="diameter of the relief valve port (Eq 11)" causality="parameter" variability="fixed" unit="m" min="0.0001" max="0.05" start="0.006"/>
    <Float64 name="relief_valve.alpha" valueReference="68" description="cone half angle (Eq 11)" causality="parameter" variability="fixed" unit="rad" min="0.05" max="1.5" start="0.35"/>
    <Float64 name="relief_valve.Cdj" valueReference="69" description="discharge coefficient of the relief valve (Eq 10)" causality="parameter" variability="fixed" unit="1" min="0.1" max="1" start="0.7"/>
    <Float64 name="relief_valve.Aj" valueReference="70" description="area on which the control pressure acts (Eq 12, 13)" causality="parameter" variability="fixed" unit="m2" min="1e-7" max="0.001" start="2.83e-5"/>
    <Float64 name="relief_valve.Mj" valueReference="71" description="mass of the moving parts of the relief valve (Eq 13)" causality="parameter" variability="fixed" unit="kg" min="1e-5" max="1" start="0.005"/>
    <Float64 name="relief_valve.Bj" valueReference="72" description="damping coefficient of the relief valve (Eq 13)" causality="parameter" variability="fixed" unit="N.s/m" min="0" max="10000" start="5"/>
    <Float64 name="relief_valve.Kj" valueReference="73" description="pressure-regulating spring stiffness (Eq 13)" causality="parameter" variability="fixed" unit="N/m" min="1" max="1000000" start="4000"/>
    <Float64 name="relief_valve.ks" valueReference="74" description="steady flow-force coefficient of the cone (Eq 13)" causality="parameter" variability="fixed" unit="N/(m.Pa)" min="0" max="1" start="0.0085"/>
    <Float64 name="relief_valve.x_max" valueReference="75" description="largest cone lift, set by the limit slot" causality="parameter" variability="fixed" unit="m" min="1e-5" max="0.01" start="0.0015"/>
    <Float64 name="relief_valve.Vh" valueReference="76" description="volume at the relief valve inlet (Eq 10)" causality="parameter" variability="fixed" unit="m3" min="1e-8" max="0.001" start="2e-6"/>
    <Float64 name="relief_valve.Vcj" valueReference="77" description="control chamber volume (Eq 12)" causality="parameter" variability="fixed" unit="m3" min="1e-9" max="0.0001" start="1e-7"/>
    <Float64 name="relief_valve.delta" valueReference="78" description="damping orifice diameter (Eq 15)" causality="parameter" variability="fixed" unit="m" min="1e-5" max="0.005" start="0.0005"/>
    <Float64 name="relief_valve.l" valueReference="79" description="damping orifice length (Eq 15)" causality="parameter" variability="fixed" unit="m" min="0.0001" max="0.1" start="0.005"/>
    <Float64 name="relief_valve.dp_tr" valueReference="80" description="pressure drop below which the seat flow turns laminar" causality="parameter" variability="fixed" unit="Pa" min="1" max="1000000" start="20000"/>
    <Float64 name="prototype.Mc" valueReference="81" description="mass of the prototype spool (Eq 17)" causality="parameter" variability="fixed" unit="kg" min="1e-5" max="1" start="0.008"/>
    <Float64 name="prototype.Bc" valueReference="82" description="damping coefficient of the prototype spool (Eq 17)" causality="parameter" variability="fixed" unit="N.s/m" min="0" max="10000" start="10"/>
    <Float64 name="prototype.Kc" valueReference="83" description="centring spring stiffness, each end (Eq 17)" causality="parameter" variability="fixed" unit="N/m" min="0" max="1000000" start="500"/>
    <Float64 name="prototype.Kfg" valueReference="84" description="feedback spring stiffness between armature and spool (Eq 17)" causality="parameter" variability="fixed" unit="N/m" min="0" max="1000000" start="850"/>
    <Float64 name="prototype.r_f" valueReference="85" description="feedback spring length from the armature pivot to the spool (r in Eq 17)" causality="parameter" variability="fixed" unit="m" min="0.001" max="0.1" start="0.005"/>
    <Float64 name="prototype.Ac" valueReference="86" description="area on which the brake pressure feeds back (Eq 17)" causality="parameter" variability="fixed" unit="m2" min="1e-7" max="0.001" start="1.5e-5"/>
    <Float64 name="prototype.A_h" valueReference="87" description="area on which the return pressure pushes the prototype spool open" causality="parameter" variability="fixed" unit="m2" min="0" max="0.001" start="2.5e-6"/>
    <Float64 name="solver.rtol" valueReference="88" description="relative tolerance of the internal integrator; a value set with fmi3SetFloat64 wins, else the tolerance of fmi3EnterInitializationMode (when defined) sets it; tunable" causality="parameter" variability="tunable" unit="1" min="1e-12" max="0.01" start="1e-6"/>
    <Enumeration name="solver.communication_points" valueReference="89" description="communication points with continuous inputs: 1 = step past and interpolate, 2 = land on each (points where inputs change are always landed on)" causality="parameter" variability="fixed" declaredType="CommunicationPoints" start="1"/>
    <Int32 name="solver.max_steps" valueReference="90" description="largest number of integrator step attempts within one communication step; beyond it the step fails (fmi3Discard); tunable" causality="parameter" variability="tunable" min="1" max="100000000" start="500000"/>
    <Int32 name="return_line.segments" valueReference="91" description="number of lumped segments of the return line" causality="parameter" variability="fixed" min="1" max="16" start="4"/>
    <Int32 name="brake_line.segments" valueReference="92" description="number of lumped segments of the brake line" causality="parameter" variability="fixed" min="1" max="16" start="4"/>
    <Enumeration name="load" valueReference="93" description="far end of the brake line: 1 = rig (the actuator of Eq 8-9, F_load its input), 2 = port (transmission line to the importer&apos;s brake model: brake_port.p, brake_port.q in, brake_port.c out)" causality="parameter" variability="fixed" declaredType="LoadType" start="1"/>
    <Float64 name="brake_line.p_wave" valueReference="94" description="gauge pressure at which the port&apos;s transmission line takes the oil&apos;s effective bulk modulus for its wave speed and impedance (load = port)" causality="parameter" variability="fixed" unit="Pa" displayUnit="MPa" min="0" max="35000000" start="5000000"/>
    <Float64 name="brake_port.p" valueReference="95" description="gauge pressure at the brake&apos;s inlet, from the importer&apos;s brake model (load = port; ignored for rig)" causality="input" variability="continuous" unit="Pa" displayUnit="MPa" min="-101325" max="100000000" nominal="10000000" start="0"/>
    <Float64 name="brake_port.q" valueReference="96" description="flow from the brake line into the brake, from the importer&apos;s brake model (load = port; ignored for rig)" causality="input" variability="continuous" unit="m3/s" displayUnit="L/min" min="-0.01" max="0.01" nominal="1e-5" start="0"/>
    <Float64 name="brake_port.c" valueReference="97" description="wave the brake line delivers at the brake end: the brake&apos;s inlet pressure is p = c - Zc*q (load = port; 0 for rig)" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="10000000"/>
    <Float64 name="brake_port.Zc" valueReference="98" description="characteristic impedance of the brake line as a transmission line" causality="calculatedParameter" variability="fixed" initial="calculated" unit="Pa.s/m3" nominal="10000000000"/>
    <Float64 name="brake_port.T" valueReference="99" description="wave delay of the brake line, brake_line.L over the wave speed; the exchange is exact for communication steps up to T" causality="calculatedParameter" variability="fixed" initial="calculated" unit="s" displayUnit="ms" nominal="0.001"/>
    <Float64 name="torque_motor.theta" valueReference="100" description="armature / jet-pipe deflection angle (Eq 2)" causality="local" variability="continuous" initial="calculated" unit="rad" nominal="0.001"/>
    <Float64 name="torque_motor.omega" valueReference="101" description="armature angular velocity (Eq 2)" causality="local" variability="continuous" initial="calculated" unit="rad/s" nominal="1"/>
    <Float64 name="jet_pipe.p_L" valueReference="102" description="jet-pipe amplifier load pressure pL (Eq 4)" causality="local" variability="continuous" initial="calculated" unit="Pa" nominal="1000000"/>
    <Float64 name="spool.x" valueReference="103" description="power-spool displacement xv (prototype: xc, Eq 17), positive opens P1 to B (Eq 5)" causality="local" variability="continuous" initial="calculated" unit="m" nominal="1e-5"/>
    <Float64 name="spool.v" valueReference="104" description="power-spool velocity (Eq 5, 17)" causality="local" variability="continuous" initial="calculated" unit="m/s" nominal="0.01"/>
    <Float64 name="actuator.y" valueReference="105" description="brake piston displacement (Eq 9)" causality="local" variability="continuous" initial="calculated" unit="m" nominal="0.001"/>
    <Float64 name="actuator.v" valueReference="106" description="brake piston velocity (Eq 9)" causality="local" variability="continuous" initial="calculated" unit="m/s" nominal="0.01"/>
    <Float64 name="relief_valve.x" valueReference="107" description="relief valve cone lift xj (Eq 13)" causality="local" variability="continuous" initial="calculated" unit="m" nominal="1e-5"/>
    <Float64 name="relief_valve.v" valueReference="108" description="relief valve cone velocity (Eq 13)" causality="local" variability="continuous" initial="calculated" unit="m/s" nominal="0.01"/>
    <Float64 name="relief_valve.p_cj" valueReference="109" description="relief valve control chamber pressure pcj (Eq 12)" causality="local" variability="continuous" initial="calculated" unit="Pa" nominal="100000"/>
    <Float64 name="brake_line.p" valueReference="110" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated" unit="Pa" nominal="1000000">
      <Dimension start="17"/>
    </Float64>
    <Float64 name="brake_line.q" valueReference="127" description="brake-line segment flows, q[k] from node k-1 to node k; entry i is brake_line.q[i + 1]" causality="local" variability="continuous" initial="calculated" unit="m3/s" nominal="1e-5">
      <Dimension start="16"/>
    </Float64>
    <Float64 name="return_line.p" valueReference="143" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated" unit="Pa" nominal="100000">
      <Dimension start="17"/>
    </Float64>
    <Float64 name="return_line.q" valueReference="160" description="return-line segment flows, q[k] from node k-1 to node k; entry i is return_line.q[i + 1]" causality="local" variability="continuous" initial="calculated" unit="m3/s" nominal="1e-6">
      <Dimension start="16"/>
    </Float64>
    <Float64 name="der(torque_motor.theta)" valueReference="176" description="time derivative of torque_motor.theta" causality="local" variability="continuous" initial="calculated" unit="rad/s" derivative="100"/>
    <Float64 name="der(torque_motor.omega)" valueReference="177" description="time derivative of torque_motor.omega" causality="local" variability="continuous" initial="calculated" unit="rad/s2" derivative="101"/>
    <Float64 name="der(jet_pipe.p_L)" valueReference="178" description="time derivative of jet_pipe.p_L" causality="local" variability="continuous" initial="calculated" unit="Pa/s" derivative="102"/>
    <Float64 name="der(spool.x)" valueReference="179" description="time derivative of spool.x" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="103"/>
    <Float64 name="der(spool.v)" valueReference="180" description="time derivative of spool.v" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="104"/>
    <Float64 name="der(actuator.y)" valueReference="181" description="time derivative of actuator.y" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="105"/>
    <Float64 name="der(actuator.v)" valueReference="182" description="time derivative of actuator.v" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="106"/>
    <Float64 name="der(relief_valve.x)" valueReference="183" description="time derivative of relief_valve.x" causality="local" variability="continuous" initial="calculated" unit="m/s" derivative="107"/>
    <Float64 name="der(relief_valve.v)" valueReference="184" description="time derivative of relief_valve.v" causality="local" variability="continuous" initial="calculated" unit="m/s2" derivative="108"/>
    <Float64 name="der(relief_valve.p_cj)" valueReference="185" description="time derivative of relief_valve.p_cj" causality="local" variability="continuous" initial="calculated" unit="Pa/s" derivative="109"/>
    <Float64 name="der(brake_line.p)" valueReference="186" description="derivative of brake_line.p" causality="local" variability="continuous" initial="calculated" unit="Pa/s" derivative="110">
      <Dimension start="17"/>
    </Float64>
    <Float64 name="der(brake_line.q)" valueReference="203" description="derivative of brake_line.q; entry i is brake_line.q[i + 1]" causality="local" variability="continuous" initial="calculated" unit="m3/s2" derivative="127">
      <Dimension start="16"/>
    </Float64>
    <Float64 name="der(return_line.p)" valueReference="219" description="derivative of return_line.p" causality="local" variability="continuous" initial="calculated" unit="Pa/s" derivative="143">
      <Dimension start="17"/>
    </Float64>
    <Float64 name="der(return_line.q)" valueReference="236" description="derivative of return_line.q; entry i is return_line.q[i + 1]" causality="local" variability="continuous" initial="calculated" unit="m3/s2" derivative="160">
      <Dimension start="16"/>
    </Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="3" dependencies="110" dependenciesKind="dependent"/>
    <Output valueReference="4" dependencies="110" dependenciesKind="dependent"/>
    <Output valueReference="5" dependencies="143" dependenciesKind="dependent"/>
    <Output valueReference="6" dependencies="143" dependenciesKind="dependent"/>
    <Output valueReference="7" dependencies="102" dependenciesKind="dependent"/>
    <Output valueReference="8" dependencies="103" dependenciesKind="dependent"/>
    <Output valueReference="9" dependencies="100" dependenciesKind="dependent"/>
    <Output valueReference="10" dependencies="105" dependenciesKind="dependent"/>
    <Output valueReference="11" dependencies="106" dependenciesKind="dependent"/>
    <Output valueReference="12" dependencies="1 103 110 143" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="13" dependencies="107 143" dependenciesKind="dependent dependent"/>
    <Output valueReference="14" dependencies="107" dependenciesKind="dependent"/>
    <Output valueReference="15" dependencies="1 103 110 143" dependenciesKind="dependent dependent dependent dependent"/>
    <Output valueReference="97" dependencies=""/>
    <ContinuousStateDerivative valueReference="176"/>
    <ContinuousStateDerivative valueReference="177"/>
    <ContinuousStateDerivative valueReference="178"/>
    <ContinuousStateDerivative valueReference="179"/>
    <ContinuousStateDerivative valueReference="180"/>
    <ContinuousStateDerivative valueReference="181"/>
    <ContinuousStateDerivative valueReference="182"/>
    <ContinuousStateDerivative valueReference="183"/>
    <ContinuousStateDerivative valueReference="184"/>
    <ContinuousStateDerivative valueReference="185"/>
    <ContinuousStateDerivative valueReference="186"/>
    <ContinuousStateDerivative valueReference="203"/>
    <ContinuousStateDerivative valueReference="219"/>
    <ContinuousStateDerivative valueReference="236"/>
    <InitialUnknown valueReference="3"/>
    <InitialUnknown valueReference="4"/>
    <InitialUnknown valueReference="5"/>
    <InitialUnknown valueReference="6"/>
    <InitialUnknown valueReference="7"/>
    <InitialUnknown valueReference="8"/>
    <InitialUnknown valueReference="9"/>
    <InitialUnknown valueReference="10"/>
    <InitialUnknown valueReference="11"/>
    <InitialUnknown valueReference="12"/>
    <InitialUnknown valueReference="13"/>
    <InitialUnknown valueReference="14"/>
    <InitialUnknown valueReference="15"/>
    <InitialUnknown valueReference="97"/>
    <InitialUnknown valueReference="98"/>
    <InitialUnknown valueReference="99"/>
    <InitialUnknown valueReference="100"/>
    <InitialUnknown valueReference="101"/>
    <InitialUnknown valueReference="102"/>
    <InitialUnknown valueReference="103"/>
    <InitialUnknown valueReference="104"/>
    <InitialUnknown valueReference="105"/>
    <InitialUnknown valueReference="106"/>
    <InitialUnknown valueReference="107"/>
    <InitialUnknown valueReference="108"/>
    <InitialUnknown valueReference="109"/>
    <InitialUnknown valueReference="110"/>
    <InitialUnknown valueReference="127"/>
    <InitialUnknown valueReference="143"/>
    <InitialUnknown valueReference="160"/>
    <InitialUnknown valueReference="176"/>
    <InitialUnknown valueReference="177"/>
    <InitialUnknown valueReference="178"/>
    <InitialUnknown valueReference="179"/>
    <InitialUnknown valueReference="180"/>
    <InitialUnknown valueReference="181"/>
    <InitialUnknown valueReference="182"/>
    <InitialUnknown valueReference="183"/>
    <InitialUnknown valueReference="184"/>
    <InitialUnknown valueReference="185"/>
    <InitialUnknown valueReference="186"/>
    <InitialUnknown valueReference="203"/>
    <InitialUnknown valueReference="219"/>
    <InitialUnknown valueReference="236"/>
  </ModelStructure>
</fmiModelDescription>
