<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BrakePressureServoValve" guid="{9aa4f3ff-3550-c011-b45b-add31ae566b8}" description="Two-stage jet-pipe brake pressure servo valve (TSBPSV) with brake actuator, brake and return lines and DBD relief valve (Zhang et al., Processes 2021, 9, 979)" version="0.1.0" generationTool="brake-pressure-servo-valve build.rs" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="BrakePressureServoValve" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="BrakePressureServoValve" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="1" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
    <SimpleType name="ValveType" description="Which power stage is simulated">
      <Enumeration>
        <Item name="TSBPSV" value="1" description="two-stage valve with feedback channels at both spool ends (Eq 5)"/>
        <Item name="prototype" value="2" description="prototype valve with feedback spring, no end feedback channels (Eq 17)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="LoadType" description="What is at the far end of the brake line">
      <Enumeration>
        <Item name="rig" value="1" description="the paper&apos;s test rig: the brake actuator (Eq 8-9) at the end of the lumped brake line, F_load the force of a coupled brake model on its piston"/>
        <Item name="port" value="2" description="a hydraulic port: the brake line is a transmission line (delay brake_port.T, impedance brake_port.Zc) ending at the importer&apos;s brake model, which answers p = c - Zc*q"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="CommunicationPoints" description="How the integrator treats a communication point at which the inputs go on as they were">
      <Enumeration>
        <Item name="interpolate" value="1" description="step past it at the size the error control chooses and report it from the dense output (order 3)"/>
        <Item name="land" value="2" description="shorten a step to end exactly on it"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logEvents" description="a handful of messages per run: the experiment (start, stop, tolerance), state machine transitions, tunable parameters changed between steps, FMU states restored"/>
    <Category name="logCalls" description="verbose: every call that succeeded, with its arguments and values, one message per call"/>
    <Category name="logStatusWarning" description="calls that returned fmi2Warning"/>
    <Category name="logStatusDiscard" description="calls that returned fmi2Discard (for example an integrator failure)"/>
    <Category name="logStatusError" description="calls that returned fmi2Error"/>
    <Category name="logStatusFatal" description="calls that returned fmi2Fatal"/>
    <Category name="logAll" description="all of the above"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-6" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="current" valueReference="0" description="torque-motor control current (Eq 1)" causality="input" variability="continuous">
      <Real unit="A" displayUnit="mA" min="-1" max="1" nominal="0.04" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="p_supply" valueReference="1" description="supply pressure at port P (ideal source, Table 3)" causality="input" variability="continuous">
      <Real unit="Pa" displayUnit="MPa" min="0" max="35000000" nominal="15000000" start="15000000"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="F_load" valueReference="2" description="external force on the brake piston against its stroke (Eq 9), from a coupled brake model" causality="input" variability="continuous">
      <Real unit="N" nominal="1000" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="p_brake" valueReference="3" description="brake actuator chamber pressure (Eq 8)" causality="output" variability="continuous">
      <Real unit="Pa" displayUnit="MPa" nominal="10000000"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="p_port_B" valueReference="4" description="pressure at the valve&apos;s brake port B (valve end of the brake line)" causality="output" variability="continuous">
      <Real unit="Pa" displayUnit="MPa" nominal="10000000"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="p_return" valueReference="5" description="return pressure at the valve&apos;s port H (Eq 5 feedback channel)" causality="output" variability="continuous">
      <Real unit="Pa" displayUnit="MPa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="p_relief" valueReference="6" description="pressure at the relief valve inlet (Eq 10)" causality="output" variability="continuous">
      <Real unit="Pa" displayUnit="MPa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="p_pilot" valueReference="7" description="jet-pipe amplifier load pressure pL (Eq 4)" causality="output" variability="continuous">
      <Real unit="Pa" displayUnit="MPa" nominal="10000000"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="x_spool" valueReference="8" description="power-spool displacement xv, positive opens P1 to B (Eq 5)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm" nominal="0.0001"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="theta" valueReference="9" description="armature / jet-pipe deflection angle (Eq 2)" causality="output" variability="continuous">
      <Real unit="rad" displayUnit="deg" nominal="0.001"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="y_piston" valueReference="10" description="brake piston displacement (Eq 9)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="v_piston" valueReference="11" description="brake piston velocity (Eq 9)" causality="output" variability="continuous">
      <Real unit="m/s" nominal="0.1"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="Q_brake" valueReference="12" description="load flow QL through the metering edges into port B, positive from P1 (Eq 7)" causality="output" variability="continuous">
      <Real unit="m3/s" displayUnit="L/min" nominal="0.0001"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="Q_relief" valueReference="13" description="flow through the relief valve cone to tank (Eq 10)" causality="output" variability="continuous">
      <Real unit="m3/s" displayUnit="L/min" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="x_relief" valueReference="14" description="relief valve cone lift xj (Eq 13)" causality="output" variability="continuous">
      <Real unit="m" displayUnit="mm" nominal="0.0001"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="Q_supply" valueReference="15" description="flow drawn from the supply: jet nozzle, metering edge P1-B and leakage" causality="output" variability="continuous">
      <Real unit="m3/s" displayUnit="L/min" nominal="0.0001"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="valve" valueReference="16" description="power stage: 1 = TSBPSV (Eq 5), 2 = prototype (Eq 17)" causality="parameter" variability="fixed">
      <Enumeration declaredType="ValveType" start="1"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="oil.rho" valueReference="17" description="oil density" causality="parameter" variability="fixed">
      <Real unit="kg/m3" min="500" max="1200" start="850"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="oil.beta" valueReference="18" description="bulk modulus of the air-free liquid (beta in Eq 4, 8, 10, 12; with entrained air the effective bulk modulus falls at low pressure, validation/MODEL.md)" causality="parameter" variability="fixed">
      <Real unit="Pa" min="100000000" max="3000000000" start="1700000000"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="oil.nu" valueReference="19" description="kinematic viscosity; mu = rho*nu in Eq 15 and the line friction" causality="parameter" variability="fixed">
      <Real unit="m2/s" min="1e-7" max="0.001" start="1.4e-5"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="oil.air_fraction" valueReference="20" description="volume fraction of entrained air in the oil at atmospheric pressure; its bubbles set the compliance at low pressure (0: the constant bulk modulus beta)" causality="parameter" variability="fixed">
      <Real unit="1" min="0" max="0.2" start="0.005"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="oil.polytropic_index" valueReference="21" description="polytropic index n of the entrained air: bubble volume proportional to (partial air pressure)^(-1/n)" causality="parameter" variability="fixed">
      <Real unit="1" min="1" max="1.4" start="1"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="oil.p_atm" valueReference="22" description="absolute pressure of the gauge reference: absolute pressure = gauge pressure + p_atm" causality="parameter" variability="fixed">
      <Real unit="Pa" min="10000" max="1000000" start="101325"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="oil.p_vapour" valueReference="23" description="absolute vapour pressure of the oil: the bubbles hold vapour at p_vapour and grow without bound as the pressure falls to it (column separation)" causality="parameter" variability="fixed">
      <Real unit="Pa" min="0" max="50000" start="1000"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="torque_motor.Kt" valueReference="24" description="electromagnetic torque coefficient (Eq 1)" causality="parameter" variability="fixed">
      <Real unit="N.m/A" min="0" start="0.9"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="torque_motor.Ja" valueReference="25" description="moment of inertia of the armature / jet-pipe assembly (Eq 2)" causality="parameter" variability="fixed">
      <Real unit="kg.m2" min="1e-9" max="0.001" start="5.5e-7"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="torque_motor.Ba" valueReference="26" description="viscous damping of the armature (Eq 2)" causality="parameter" variability="fixed">
      <Real unit="N.m.s/rad" min="0" max="1" start="0.005"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="torque_motor.Ka" valueReference="27" description="spring-tube stiffness (Eq 2)" causality="parameter" variability="fixed">
      <Real unit="N.m/rad" min="0" max="1000" start="21.5"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="torque_motor.Km" valueReference="28" description="magnetic spring stiffness (Eq 1); Ka - Km must stay positive" causality="parameter" variability="fixed">
      <Real unit="N.m/rad" min="0" max="1000" start="13.1"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="torque_motor.i_max" valueReference="29" description="rated current; beyond it the magnetic circuit saturates smoothly" causality="parameter" variability="fixed">
      <Real unit="A" min="0.001" max="1" start="0.05"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="torque_motor.theta_max" valueReference="30" description="angle at which the armature meets the pole pieces (travel stop)" causality="parameter" variability="fixed">
      <Real unit="rad" min="0.0001" max="0.1" start="0.01"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="jet_pipe.kq" valueReference="31" description="flow gain of the jet-pipe amplifier per unit jet displacement at p_ref (Eq 3)" causality="parameter" variability="fixed">
      <Real unit="m2/s" min="0" max="10" start="0.02"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="jet_pipe.kc" valueReference="32" description="flow-pressure coefficient of the jet-pipe amplifier at p_ref (Eq 3)" causality="parameter" variability="fixed">
      <Real unit="m3/(s.Pa)" min="1e-16" max="1e-9" start="6e-13"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="jet_pipe.r" valueReference="33" description="jet-pipe length from the pivot to the nozzle (Eq 3)" causality="parameter" variability="fixed">
      <Real unit="m" min="0.001" max="0.2" start="0.045"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="jet_pipe.Vcv" valueReference="34" description="volume of the receiver / spool end chambers (Eq 4)" causality="parameter" variability="fixed">
      <Real unit="m3" min="1e-9" max="0.0001" start="1.9e-7"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="jet_pipe.p_ref" valueReference="35" description="reference supply pressure for kq and kc" causality="parameter" variability="fixed">
      <Real unit="Pa" min="1000000" max="35000000" start="15000000"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="jet_pipe.recovery" valueReference="36" description="largest blocked load pressure as a fraction of supply pressure" causality="parameter" variability="fixed">
      <Real unit="1" min="0.1" max="1" start="0.8"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="jet_pipe.d_nozzle" valueReference="37" description="jet nozzle diameter (flow Qs of Eq 16)" causality="parameter" variability="fixed">
      <Real unit="m" min="1e-5" max="0.002" start="0.00025"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="jet_pipe.Cd_nozzle" valueReference="38" description="discharge coefficient of the jet nozzle" causality="parameter" variability="fixed">
      <Real unit="1" min="0.1" max="1" start="0.8"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="spool.A1" valueReference="39" description="spool end area on which the pilot pressure acts (Eq 4, 5)" causality="parameter" variability="fixed">
      <Real unit="m2" min="1e-7" max="0.001" start="1.93e-5"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="spool.A2" valueReference="40" description="area of the feedback channels at both spool ends (Eq 5)" causality="parameter" variability="fixed">
      <Real unit="m2" min="0" max="0.001" start="1.25e-5"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="spool.Mv" valueReference="41" description="mass of the power spool (Eq 5)" causality="parameter" variability="fixed">
      <Real unit="kg" min="1e-5" max="1" start="0.005"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="spool.Bv" valueReference="42" description="damping coefficient of the power spool (Eq 5)" causality="parameter" variability="fixed">
      <Real unit="N.s/m" min="0" max="10000" start="30"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="spool.K" valueReference="43" description="spool spring stiffness (Eq 5)" causality="parameter" variability="fixed">
      <Real unit="N/m" min="0" max="10000000" start="60000"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="spool.x_v0" valueReference="44" description="initial compression of the spool spring (Eq 5)" causality="parameter" variability="fixed">
      <Real unit="m" min="0" max="0.01" start="0.0001"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="spool.W" valueReference="45" description="area gradient of the metering edges (Eq 6, 7)" causality="parameter" variability="fixed">
      <Real unit="m" min="0.0001" max="0.1" start="0.0025"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="spool.Cd" valueReference="46" description="discharge coefficient of the metering edges (Eq 6, 7)" causality="parameter" variability="fixed">
      <Real unit="1" min="0.1" max="1" start="0.61"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="spool.Cv" valueReference="47" description="velocity coefficient of the metering jets (steady flow force)" causality="parameter" variability="fixed">
      <Real unit="1" min="0.5" max="1" start="0.98"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="spool.jet_angle" valueReference="48" description="angle of the metering jets to the spool axis (steady flow force)" causality="parameter" variability="fixed">
      <Real unit="rad" min="0" max="1.5708" start="1.204"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="spool.underlap" valueReference="49" description="underlap of each metering edge at null" causality="parameter" variability="fixed">
      <Real unit="m" min="0" max="0.0001" start="2e-6"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="spool.x_max" valueReference="50" description="spool travel stop, both directions" causality="parameter" variability="fixed">
      <Real unit="m" min="1e-5" max="0.01" start="0.0008"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="spool.dp_tr" valueReference="51" description="pressure drop below which the metering flow turns laminar (Eq 7 regularised)" causality="parameter" variability="fixed">
      <Real unit="Pa" min="1" max="1000000" start="50000"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="actuator.Ag" valueReference="52" description="effective piston area of the brake actuator (Eq 8, 9)" causality="parameter" variability="fixed">
      <Real unit="m2" min="1e-6" max="0.1" start="0.000615"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="actuator.Cb" valueReference="53" description="leakage coefficient of the brake actuator (Eq 8)" causality="parameter" variability="fixed">
      <Real unit="m3/(s.Pa)" min="0" max="1e-9" start="2.38e-13"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="actuator.Vgb" valueReference="54" description="brake cavity: actuator chamber plus brake line (Eq 8); the line&apos;s own volume is taken out of it" causality="parameter" variability="fixed">
      <Real unit="m3" min="1e-7" max="0.01" start="0.0002"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="actuator.Mg" valueReference="55" description="moving mass of the actuator piston and load (Eq 9)" causality="parameter" variability="fixed">
      <Real unit="kg" min="0.001" max="1000" start="13.1"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="actuator.Bg" valueReference="56" description="viscous damping of the actuator piston (Eq 9); tunable" causality="parameter" variability="tunable">
      <Real unit="N.s/m" min="0" max="1000000" start="50"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="actuator.B_seal" valueReference="57" description="viscous seal friction of the actuator piston, added to Bg in Eq 9; tunable" causality="parameter" variability="tunable">
      <Real unit="N.s/m" min="0" max="1000000" start="3000"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="actuator.Kg" valueReference="58" description="load spring stiffness on the actuator piston (Eq 9); tunable" causality="parameter" variability="tunable">
      <Real unit="N/m" min="0" max="1000000000" start="1000000"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="actuator.y_max" valueReference="59" description="piston stroke; end stops at 0 and y_max" causality="parameter" variability="fixed">
      <Real unit="m" min="0.001" max="1" start="0.03"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="brake_line.d" valueReference="60" description="inner diameter of the brake line" causality="parameter" variability="fixed">
      <Real unit="m" min="0.001" max="0.05" start="0.006"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="brake_line.L" valueReference="61" description="length of the brake line" causality="parameter" variability="fixed">
      <Real unit="m" min="0.01" max="100" start="1.5"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="brake_line.V_port" valueReference="62" description="volume at the valve end of the brake line" causality="parameter" variability="fixed">
      <Real unit="m3" min="1e-8" max="0.0001" start="2e-6"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="return_line.d" valueReference="63" description="inner diameter of the return line" causality="parameter" variability="fixed">
      <Real unit="m" min="0.001" max="0.05" start="0.006"/>
    </ScalarVariable>
    <!-- index 65 -->
    <ScalarVariable name="return_line.L" valueReference="64" description="length of the return line" causality="parameter" variability="fixed">
      <Real unit="m" min="0.01" max="100" start="1.01"/>
    </ScalarVariable>
    <!-- index 66 -->
    <ScalarVariable name="return_line.V_port" valueReference="65" description="volume at the valve end of the return line" causality="parameter" variability="fixed">
      <Real unit="m3" min="1e-8" max="0.0001" start="2e-6"/>
    </ScalarVariable>
    <!-- index 67 -->
    <ScalarVariable name="relief_valve.p_set" valueReference="66" description="return back pressure held at the quiescent flow; sets the spring preload x_j0; tunable (the preload is recomputed)" causality="parameter" variability="tunable">
      <Real unit="Pa" min="10000" max="5000000" start="600000"/>
    </ScalarVariable>
    <!-- index 68 -->
    <ScalarVariable name="relief_valve.D" valueReference="67" description="diameter of the relief valve port (Eq 11)" causality="parameter" variability="fixed">
      <Real unit="m" min="0.0001" max="0.05" start="0.006"/>
    </ScalarVariable>
    <!-- index 69 -->
    <ScalarVariable name="relief_valve.alpha" valueReference="68" description="cone half angle (Eq 11)" causality="parameter" variability="fixed">
      <Real unit="rad" min="0.05" max="1.5" start="0.35"/>
    </ScalarVariable>
    <!-- index 70 -->
    <ScalarVariable name="relief_valve.Cdj" valueReference="69" description="discharge coefficient of the relief valve (Eq 10)" causality="parameter" variability="fixed">
      <Real unit="1" min="0.1" max="1" start="0.7"/>
    </ScalarVariable>
    <!-- index 71 -->
    <ScalarVariable name="relief_valve.Aj" valueReference="70" description="area on which the control pressure acts (Eq 12, 13)" causality="parameter" variability="fixed">
      <Real unit="m2" min="1e-7" max="0.001" start="2.83e-5"/>
    </ScalarVariable>
    <!-- index 72 -->
    <ScalarVariable name="relief_valve.Mj" valueReference="71" description="mass of the moving parts of the relief valve (Eq 13)" causality="parameter" variability="fixed">
      <Real unit="kg" min="1e-5" max="1" start="0.005"/>
    </ScalarVariable>
    <!-- index 73 -->
    <ScalarVariable name="relief_valve.Bj" valueReference="72" description="damping coefficient of the relief valve (Eq 13)" causality="parameter" variability="fixed">
      <Real unit="N.s/m" min="0" max="10000" start="5"/>
    </ScalarVariable>
    <!-- index 74 -->
    <ScalarVariable name="relief_valve.Kj" valueReference="73" description="pressure-regulating spring stiffness (Eq 13)" causality="parameter" variability="fixed">
      <Real unit="N/m" min="1" max="1000000" start="4000"/>
    </ScalarVariable>
    <!-- index 75 -->
    <ScalarVariable name="relief_valve.ks" valueReference="74" description="steady flow-force coefficient of the cone (Eq 13)" causality="parameter" variability="fixed">
      <Real unit="N/(m.Pa)" min="0" max="1" start="0.0085"/>
    </ScalarVariable>
    <!-- index 76 -->
    <ScalarVariable name="relief_valve.x_max" valueReference="75" description="largest cone lift, set by the limit slot" causality="parameter" variability="fixed">
      <Real unit="m" min="1e-5" max="0.01" start="0.0015"/>
    </ScalarVariable>
    <!-- index 77 -->
    <ScalarVariable name="relief_valve.Vh" valueReference="76" description="volume at the relief valve inlet (Eq 10)" causality="parameter" variability="fixed">
      <Real unit="m3" min="1e-8" max="0.001" start="2e-6"/>
    </ScalarVariable>
    <!-- index 78 -->
    <ScalarVariable name="relief_valve.Vcj" valueReference="77" description="control chamber volume (Eq 12)" causality="parameter" variability="fixed">
      <Real unit="m3" min="1e-9" max="0.0001" start="1e-7"/>
    </ScalarVariable>
    <!-- index 79 -->
    <ScalarVariable name="relief_valve.delta" valueReference="78" description="damping orifice diameter (Eq 15)" causality="parameter" variability="fixed">
      <Real unit="m" min="1e-5" max="0.005" start="0.0005"/>
    </ScalarVariable>
    <!-- index 80 -->
    <ScalarVariable name="relief_valve.l" valueReference="79" description="damping orifice length (Eq 15)" causality="parameter" variability="fixed">
      <Real unit="m" min="0.0001" max="0.1" start="0.005"/>
    </ScalarVariable>
    <!-- index 81 -->
    <ScalarVariable name="relief_valve.dp_tr" valueReference="80" description="pressure drop below which the seat flow turns laminar" causality="parameter" variability="fixed">
      <Real unit="Pa" min="1" max="1000000" start="20000"/>
    </ScalarVariable>
    <!-- index 82 -->
    <ScalarVariable name="prototype.Mc" valueReference="81" description="mass of the prototype spool (Eq 17)" causality="parameter" variability="fixed">
      <Real unit="kg" min="1e-5" max="1" start="0.008"/>
    </ScalarVariable>
    <!-- index 83 -->
    <ScalarVariable name="prototype.Bc" valueReference="82" description="damping coefficient of the prototype spool (Eq 17)" causality="parameter" variability="fixed">
      <Real unit="N.s/m" min="0" max="10000" start="10"/>
    </ScalarVariable>
    <!-- index 84 -->
    <ScalarVariable name="prototype.Kc" valueReference="83" description="centring spring stiffness, each end (Eq 17)" causality="parameter" variability="fixed">
      <Real unit="N/m" min="0" max="1000000" start="500"/>
    </ScalarVariable>
    <!-- index 85 -->
    <ScalarVariable name="prototype.Kfg" valueReference="84" description="feedback spring stiffness between armature and spool (Eq 17)" causality="parameter" variability="fixed">
      <Real unit="N/m" min="0" max="1000000" start="850"/>
    </ScalarVariable>
    <!-- index 86 -->
    <ScalarVariable name="prototype.r_f" valueReference="85" description="feedback spring length from the armature pivot to the spool (r in Eq 17)" causality="parameter" variability="fixed">
      <Real unit="m" min="0.001" max="0.1" start="0.005"/>
    </ScalarVariable>
    <!-- index 87 -->
    <ScalarVariable name="prototype.Ac" valueReference="86" description="area on which the brake pressure feeds back (Eq 17)" causality="parameter" variability="fixed">
      <Real unit="m2" min="1e-7" max="0.001" start="1.5e-5"/>
    </ScalarVariable>
    <!-- index 88 -->
    <ScalarVariable name="prototype.A_h" valueReference="87" description="area on which the return pressure pushes the prototype spool open" causality="parameter" variability="fixed">
      <Real unit="m2" min="0" max="0.001" start="2.5e-6"/>
    </ScalarVariable>
    <!-- index 89 -->
    <ScalarVariable name="solver.rtol" valueReference="88" description="relative tolerance of the internal integrator; a value set with fmi2SetReal wins, else the tolerance of fmi2SetupExperiment (when defined) sets it; tunable" causality="parameter" variability="tunable">
      <Real unit="1" min="1e-12" max="0.01" start="1e-6"/>
    </ScalarVariable>
    <!-- index 90 -->
    <ScalarVariable name="solver.communication_points" valueReference="89" description="communication points with continuous inputs: 1 = step past and interpolate, 2 = land on each (points where inputs change are always landed on)" causality="parameter" variability="fixed">
      <Enumeration declaredType="CommunicationPoints" start="1"/>
    </ScalarVariable>
    <!-- index 91 -->
    <ScalarVariable name="solver.max_steps" valueReference="90" description="largest number of integrator step attempts within one communication step; beyond it the step fails (fmi2Discard); tunable" causality="parameter" variability="tunable">
      <Integer min="1" max="100000000" start="500000"/>
    </ScalarVariable>
    <!-- index 92 -->
    <ScalarVariable name="return_line.segments" valueReference="91" description="number of lumped segments of the return line" causality="parameter" variability="fixed">
      <Integer min="1" max="16" start="4"/>
    </ScalarVariable>
    <!-- index 93 -->
    <ScalarVariable name="brake_line.segments" valueReference="92" description="number of lumped segments of the brake line" causality="parameter" variability="fixed">
      <Integer min="1" max="16" start="4"/>
    </ScalarVariable>
    <!-- index 94 -->
    <ScalarVariable name="load" valueReference="93" description="far end of the brake line: 1 = rig (the actuator of Eq 8-9, F_load its input), 2 = port (transmission line to the importer&apos;s brake model: brake_port.p, brake_port.q in, brake_port.c out)" causality="parameter" variability="fixed">
      <Enumeration declaredType="LoadType" start="1"/>
    </ScalarVariable>
    <!-- index 95 -->
    <ScalarVariable name="brake_line.p_wave" valueReference="94" description="gauge pressure at which the port&apos;s transmission line takes the oil&apos;s effective bulk modulus for its wave speed and impedance (load = port)" causality="parameter" variability="fixed">
      <Real unit="Pa" displayUnit="MPa" min="0" max="35000000" start="5000000"/>
    </ScalarVariable>
    <!-- index 96 -->
    <ScalarVariable name="brake_port.p" valueReference="95" description="gauge pressure at the brake&apos;s inlet, from the importer&apos;s brake model (load = port; ignored for rig)" causality="input" variability="continuous">
      <Real unit="Pa" displayUnit="MPa" min="-101325" max="100000000" nominal="10000000" start="0"/>
    </ScalarVariable>
    <!-- index 97 -->
    <ScalarVariable name="brake_port.q" valueReference="96" description="flow from the brake line into the brake, from the importer&apos;s brake model (load = port; ignored for rig)" causality="input" variability="continuous">
      <Real unit="m3/s" displayUnit="L/min" min="-0.01" max="0.01" nominal="1e-5" start="0"/>
    </ScalarVariable>
    <!-- index 98 -->
    <ScalarVariable name="brake_port.c" valueReference="97" description="wave the brake line delivers at the brake end: the brake&apos;s inlet pressure is p = c - Zc*q (load = port; 0 for rig)" causality="output" variability="continuous">
      <Real unit="Pa" displayUnit="MPa" nominal="10000000"/>
    </ScalarVariable>
    <!-- index 99 -->
    <ScalarVariable name="brake_port.Zc" valueReference="98" description="characteristic impedance of the brake line as a transmission line" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Pa.s/m3" nominal="10000000000"/>
    </ScalarVariable>
    <!-- index 100 -->
    <ScalarVariable name="brake_port.T" valueReference="99" description="wave delay of the brake line, brake_line.L over the wave speed; the exchange is exact for communication steps up to T" causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="s" displayUnit="ms" nominal="0.001"/>
    </ScalarVariable>
    <!-- index 101 -->
    <ScalarVariable name="torque_motor.theta" valueReference="100" description="armature / jet-pipe deflection angle (Eq 2)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad" nominal="0.001"/>
    </ScalarVariable>
    <!-- index 102 -->
    <ScalarVariable name="torque_motor.omega" valueReference="101" description="armature angular velocity (Eq 2)" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" nominal="1"/>
    </ScalarVariable>
    <!-- index 103 -->
    <ScalarVariable name="jet_pipe.p_L" valueReference="102" description="jet-pipe amplifier load pressure pL (Eq 4)" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 104 -->
    <ScalarVariable name="spool.x" valueReference="103" description="power-spool displacement xv (prototype: xc, Eq 17), positive opens P1 to B (Eq 5)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 105 -->
    <ScalarVariable name="spool.v" valueReference="104" description="power-spool velocity (Eq 5, 17)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 106 -->
    <ScalarVariable name="actuator.y" valueReference="105" description="brake piston displacement (Eq 9)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m" nominal="0.001"/>
    </ScalarVariable>
    <!-- index 107 -->
    <ScalarVariable name="actuator.v" valueReference="106" description="brake piston velocity (Eq 9)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 108 -->
    <ScalarVariable name="relief_valve.x" valueReference="107" description="relief valve cone lift xj (Eq 13)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 109 -->
    <ScalarVariable name="relief_valve.v" valueReference="108" description="relief valve cone velocity (Eq 13)" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" nominal="0.01"/>
    </ScalarVariable>
    <!-- index 110 -->
    <ScalarVariable name="relief_valve.p_cj" valueReference="109" description="relief valve control chamber pressure pcj (Eq 12)" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 111 -->
    <ScalarVariable name="brake_line.p[0]" valueReference="110" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 112 -->
    <ScalarVariable name="brake_line.p[1]" valueReference="111" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 113 -->
    <ScalarVariable name="brake_line.p[2]" valueReference="112" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 114 -->
    <ScalarVariable name="brake_line.p[3]" valueReference="113" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 115 -->
    <ScalarVariable name="brake_line.p[4]" valueReference="114" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 116 -->
    <ScalarVariable name="brake_line.p[5]" valueReference="115" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 117 -->
    <ScalarVariable name="brake_line.p[6]" valueReference="116" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 118 -->
    <ScalarVariable name="brake_line.p[7]" valueReference="117" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 119 -->
    <ScalarVariable name="brake_line.p[8]" valueReference="118" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 120 -->
    <ScalarVariable name="brake_line.p[9]" valueReference="119" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 121 -->
    <ScalarVariable name="brake_line.p[10]" valueReference="120" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 122 -->
    <ScalarVariable name="brake_line.p[11]" valueReference="121" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 123 -->
    <ScalarVariable name="brake_line.p[12]" valueReference="122" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 124 -->
    <ScalarVariable name="brake_line.p[13]" valueReference="123" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 125 -->
    <ScalarVariable name="brake_line.p[14]" valueReference="124" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 126 -->
    <ScalarVariable name="brake_line.p[15]" valueReference="125" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 127 -->
    <ScalarVariable name="brake_line.p[16]" valueReference="126" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="1000000"/>
    </ScalarVariable>
    <!-- index 128 -->
    <ScalarVariable name="brake_line.q[1]" valueReference="127" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 129 -->
    <ScalarVariable name="brake_line.q[2]" valueReference="128" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 130 -->
    <ScalarVariable name="brake_line.q[3]" valueReference="129" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 131 -->
    <ScalarVariable name="brake_line.q[4]" valueReference="130" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 132 -->
    <ScalarVariable name="brake_line.q[5]" valueReference="131" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 133 -->
    <ScalarVariable name="brake_line.q[6]" valueReference="132" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 134 -->
    <ScalarVariable name="brake_line.q[7]" valueReference="133" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 135 -->
    <ScalarVariable name="brake_line.q[8]" valueReference="134" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 136 -->
    <ScalarVariable name="brake_line.q[9]" valueReference="135" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 137 -->
    <ScalarVariable name="brake_line.q[10]" valueReference="136" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 138 -->
    <ScalarVariable name="brake_line.q[11]" valueReference="137" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 139 -->
    <ScalarVariable name="brake_line.q[12]" valueReference="138" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 140 -->
    <ScalarVariable name="brake_line.q[13]" valueReference="139" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 141 -->
    <ScalarVariable name="brake_line.q[14]" valueReference="140" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 142 -->
    <ScalarVariable name="brake_line.q[15]" valueReference="141" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 143 -->
    <ScalarVariable name="brake_line.q[16]" valueReference="142" description="brake-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-5"/>
    </ScalarVariable>
    <!-- index 144 -->
    <ScalarVariable name="return_line.p[0]" valueReference="143" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 145 -->
    <ScalarVariable name="return_line.p[1]" valueReference="144" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 146 -->
    <ScalarVariable name="return_line.p[2]" valueReference="145" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 147 -->
    <ScalarVariable name="return_line.p[3]" valueReference="146" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 148 -->
    <ScalarVariable name="return_line.p[4]" valueReference="147" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 149 -->
    <ScalarVariable name="return_line.p[5]" valueReference="148" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 150 -->
    <ScalarVariable name="return_line.p[6]" valueReference="149" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 151 -->
    <ScalarVariable name="return_line.p[7]" valueReference="150" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 152 -->
    <ScalarVariable name="return_line.p[8]" valueReference="151" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 153 -->
    <ScalarVariable name="return_line.p[9]" valueReference="152" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 154 -->
    <ScalarVariable name="return_line.p[10]" valueReference="153" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 155 -->
    <ScalarVariable name="return_line.p[11]" valueReference="154" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 156 -->
    <ScalarVariable name="return_line.p[12]" valueReference="155" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 157 -->
    <ScalarVariable name="return_line.p[13]" valueReference="156" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 158 -->
    <ScalarVariable name="return_line.p[14]" valueReference="157" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 159 -->
    <ScalarVariable name="return_line.p[15]" valueReference="158" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 160 -->
    <ScalarVariable name="return_line.p[16]" valueReference="159" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa" nominal="100000"/>
    </ScalarVariable>
    <!-- index 161 -->
    <ScalarVariable name="return_line.q[1]" valueReference="160" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 162 -->
    <ScalarVariable name="return_line.q[2]" valueReference="161" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 163 -->
    <ScalarVariable name="return_line.q[3]" valueReference="162" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 164 -->
    <ScalarVariable name="return_line.q[4]" valueReference="163" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 165 -->
    <ScalarVariable name="return_line.q[5]" valueReference="164" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 166 -->
    <ScalarVariable name="return_line.q[6]" valueReference="165" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 167 -->
    <ScalarVariable name="return_line.q[7]" valueReference="166" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 168 -->
    <ScalarVariable name="return_line.q[8]" valueReference="167" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 169 -->
    <ScalarVariable name="return_line.q[9]" valueReference="168" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 170 -->
    <ScalarVariable name="return_line.q[10]" valueReference="169" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 171 -->
    <ScalarVariable name="return_line.q[11]" valueReference="170" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 172 -->
    <ScalarVariable name="return_line.q[12]" valueReference="171" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 173 -->
    <ScalarVariable name="return_line.q[13]" valueReference="172" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 174 -->
    <ScalarVariable name="return_line.q[14]" valueReference="173" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 175 -->
    <ScalarVariable name="return_line.q[15]" valueReference="174" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 176 -->
    <ScalarVariable name="return_line.q[16]" valueReference="175" description="return-line segment flows, q[k] from node k-1 to node k" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s" nominal="1e-6"/>
    </ScalarVariable>
    <!-- index 177 -->
    <ScalarVariable name="der(torque_motor.theta)" valueReference="176" description="time derivative of torque_motor.theta" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s" derivative="101"/>
    </ScalarVariable>
    <!-- index 178 -->
    <ScalarVariable name="der(torque_motor.omega)" valueReference="177" description="time derivative of torque_motor.omega" causality="local" variability="continuous" initial="calculated">
      <Real unit="rad/s2" derivative="102"/>
    </ScalarVariable>
    <!-- index 179 -->
    <ScalarVariable name="der(jet_pipe.p_L)" valueReference="178" description="time derivative of jet_pipe.p_L" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="103"/>
    </ScalarVariable>
    <!-- index 180 -->
    <ScalarVariable name="der(spool.x)" valueReference="179" description="time derivative of spool.x" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="104"/>
    </ScalarVariable>
    <!-- index 181 -->
    <ScalarVariable name="der(spool.v)" valueReference="180" description="time derivative of spool.v" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="105"/>
    </ScalarVariable>
    <!-- index 182 -->
    <ScalarVariable name="der(actuator.y)" valueReference="181" description="time derivative of actuator.y" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="106"/>
    </ScalarVariable>
    <!-- index 183 -->
    <ScalarVariable name="der(actuator.v)" valueReference="182" description="time derivative of actuator.v" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="107"/>
    </ScalarVariable>
    <!-- index 184 -->
    <ScalarVariable name="der(relief_valve.x)" valueReference="183" description="time derivative of relief_valve.x" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s" derivative="108"/>
    </ScalarVariable>
    <!-- index 185 -->
    <ScalarVariable name="der(relief_valve.v)" valueReference="184" description="time derivative of relief_valve.v" causality="local" variability="continuous" initial="calculated">
      <Real unit="m/s2" derivative="109"/>
    </ScalarVariable>
    <!-- index 186 -->
    <ScalarVariable name="der(relief_valve.p_cj)" valueReference="185" description="time derivative of relief_valve.p_cj" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="110"/>
    </ScalarVariable>
    <!-- index 187 -->
    <ScalarVariable name="der(brake_line.p[0])" valueReference="186" description="time derivative of brake_line.p[0]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="111"/>
    </ScalarVariable>
    <!-- index 188 -->
    <ScalarVariable name="der(brake_line.p[1])" valueReference="187" description="time derivative of brake_line.p[1]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="112"/>
    </ScalarVariable>
    <!-- index 189 -->
    <ScalarVariable name="der(brake_line.p[2])" valueReference="188" description="time derivative of brake_line.p[2]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="113"/>
    </ScalarVariable>
    <!-- index 190 -->
    <ScalarVariable name="der(brake_line.p[3])" valueReference="189" description="time derivative of brake_line.p[3]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="114"/>
    </ScalarVariable>
    <!-- index 191 -->
    <ScalarVariable name="der(brake_line.p[4])" valueReference="190" description="time derivative of brake_line.p[4]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="115"/>
    </ScalarVariable>
    <!-- index 192 -->
    <ScalarVariable name="der(brake_line.p[5])" valueReference="191" description="time derivative of brake_line.p[5]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="116"/>
    </ScalarVariable>
    <!-- index 193 -->
    <ScalarVariable name="der(brake_line.p[6])" valueReference="192" description="time derivative of brake_line.p[6]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="117"/>
    </ScalarVariable>
    <!-- index 194 -->
    <ScalarVariable name="der(brake_line.p[7])" valueReference="193" description="time derivative of brake_line.p[7]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="118"/>
    </ScalarVariable>
    <!-- index 195 -->
    <ScalarVariable name="der(brake_line.p[8])" valueReference="194" description="time derivative of brake_line.p[8]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="119"/>
    </ScalarVariable>
    <!-- index 196 -->
    <ScalarVariable name="der(brake_line.p[9])" valueReference="195" description="time derivative of brake_line.p[9]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="120"/>
    </ScalarVariable>
    <!-- index 197 -->
    <ScalarVariable name="der(brake_line.p[10])" valueReference="196" description="time derivative of brake_line.p[10]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="121"/>
    </ScalarVariable>
    <!-- index 198 -->
    <ScalarVariable name="der(brake_line.p[11])" valueReference="197" description="time derivative of brake_line.p[11]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="122"/>
    </ScalarVariable>
    <!-- index 199 -->
    <ScalarVariable name="der(brake_line.p[12])" valueReference="198" description="time derivative of brake_line.p[12]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="123"/>
    </ScalarVariable>
    <!-- index 200 -->
    <ScalarVariable name="der(brake_line.p[13])" valueReference="199" description="time derivative of brake_line.p[13]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="124"/>
    </ScalarVariable>
    <!-- index 201 -->
    <ScalarVariable name="der(brake_line.p[14])" valueReference="200" description="time derivative of brake_line.p[14]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="125"/>
    </ScalarVariable>
    <!-- index 202 -->
    <ScalarVariable name="der(brake_line.p[15])" valueReference="201" description="time derivative of brake_line.p[15]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="126"/>
    </ScalarVariable>
    <!-- index 203 -->
    <ScalarVariable name="der(brake_line.p[16])" valueReference="202" description="time derivative of brake_line.p[16]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="127"/>
    </ScalarVariable>
    <!-- index 204 -->
    <ScalarVariable name="der(brake_line.q[1])" valueReference="203" description="time derivative of brake_line.q[1]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="128"/>
    </ScalarVariable>
    <!-- index 205 -->
    <ScalarVariable name="der(brake_line.q[2])" valueReference="204" description="time derivative of brake_line.q[2]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="129"/>
    </ScalarVariable>
    <!-- index 206 -->
    <ScalarVariable name="der(brake_line.q[3])" valueReference="205" description="time derivative of brake_line.q[3]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="130"/>
    </ScalarVariable>
    <!-- index 207 -->
    <ScalarVariable name="der(brake_line.q[4])" valueReference="206" description="time derivative of brake_line.q[4]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="131"/>
    </ScalarVariable>
    <!-- index 208 -->
    <ScalarVariable name="der(brake_line.q[5])" valueReference="207" description="time derivative of brake_line.q[5]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="132"/>
    </ScalarVariable>
    <!-- index 209 -->
    <ScalarVariable name="der(brake_line.q[6])" valueReference="208" description="time derivative of brake_line.q[6]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="133"/>
    </ScalarVariable>
    <!-- index 210 -->
    <ScalarVariable name="der(brake_line.q[7])" valueReference="209" description="time derivative of brake_line.q[7]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="134"/>
    </ScalarVariable>
    <!-- index 211 -->
    <ScalarVariable name="der(brake_line.q[8])" valueReference="210" description="time derivative of brake_line.q[8]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="135"/>
    </ScalarVariable>
    <!-- index 212 -->
    <ScalarVariable name="der(brake_line.q[9])" valueReference="211" description="time derivative of brake_line.q[9]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="136"/>
    </ScalarVariable>
    <!-- index 213 -->
    <ScalarVariable name="der(brake_line.q[10])" valueReference="212" description="time derivative of brake_line.q[10]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="137"/>
    </ScalarVariable>
    <!-- index 214 -->
    <ScalarVariable name="der(brake_line.q[11])" valueReference="213" description="time derivative of brake_line.q[11]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="138"/>
    </ScalarVariable>
    <!-- index 215 -->
    <ScalarVariable name="der(brake_line.q[12])" valueReference="214" description="time derivative of brake_line.q[12]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="139"/>
    </ScalarVariable>
    <!-- index 216 -->
    <ScalarVariable name="der(brake_line.q[13])" valueReference="215" description="time derivative of brake_line.q[13]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="140"/>
    </ScalarVariable>
    <!-- index 217 -->
    <ScalarVariable name="der(brake_line.q[14])" valueReference="216" description="time derivative of brake_line.q[14]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="141"/>
    </ScalarVariable>
    <!-- index 218 -->
    <ScalarVariable name="der(brake_line.q[15])" valueReference="217" description="time derivative of brake_line.q[15]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="142"/>
    </ScalarVariable>
    <!-- index 219 -->
    <ScalarVariable name="der(brake_line.q[16])" valueReference="218" description="time derivative of brake_line.q[16]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="143"/>
    </ScalarVariable>
    <!-- index 220 -->
    <ScalarVariable name="der(return_line.p[0])" valueReference="219" description="time derivative of return_line.p[0]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="144"/>
    </ScalarVariable>
    <!-- index 221 -->
    <ScalarVariable name="der(return_line.p[1])" valueReference="220" description="time derivative of return_line.p[1]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="145"/>
    </ScalarVariable>
    <!-- index 222 -->
    <ScalarVariable name="der(return_line.p[2])" valueReference="221" description="time derivative of return_line.p[2]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="146"/>
    </ScalarVariable>
    <!-- index 223 -->
    <ScalarVariable name="der(return_line.p[3])" valueReference="222" description="time derivative of return_line.p[3]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="147"/>
    </ScalarVariable>
    <!-- index 224 -->
    <ScalarVariable name="der(return_line.p[4])" valueReference="223" description="time derivative of return_line.p[4]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="148"/>
    </ScalarVariable>
    <!-- index 225 -->
    <ScalarVariable name="der(return_line.p[5])" valueReference="224" description="time derivative of return_line.p[5]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="149"/>
    </ScalarVariable>
    <!-- index 226 -->
    <ScalarVariable name="der(return_line.p[6])" valueReference="225" description="time derivative of return_line.p[6]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="150"/>
    </ScalarVariable>
    <!-- index 227 -->
    <ScalarVariable name="der(return_line.p[7])" valueReference="226" description="time derivative of return_line.p[7]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="151"/>
    </ScalarVariable>
    <!-- index 228 -->
    <ScalarVariable name="der(return_line.p[8])" valueReference="227" description="time derivative of return_line.p[8]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="152"/>
    </ScalarVariable>
    <!-- index 229 -->
    <ScalarVariable name="der(return_line.p[9])" valueReference="228" description="time derivative of return_line.p[9]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="153"/>
    </ScalarVariable>
    <!-- index 230 -->
    <ScalarVariable name="der(return_line.p[10])" valueReference="229" description="time derivative of return_line.p[10]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="154"/>
    </ScalarVariable>
    <!-- index 231 -->
    <ScalarVariable name="der(return_line.p[11])" valueReference="230" description="time derivative of return_line.p[11]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="155"/>
    </ScalarVariable>
    <!-- index 232 -->
    <ScalarVariable name="der(return_line.p[12])" valueReference="231" description="time derivative of return_line.p[12]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="156"/>
    </ScalarVariable>
    <!-- index 233 -->
    <ScalarVariable name="der(return_line.p[13])" valueReference="232" description="time derivative of return_line.p[13]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="157"/>
    </ScalarVariable>
    <!-- index 234 -->
    <ScalarVariable name="der(return_line.p[14])" valueReference="233" description="time derivative of return_line.p[14]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="158"/>
    </ScalarVariable>
    <!-- index 235 -->
    <ScalarVariable name="der(return_line.p[15])" valueReference="234" description="time derivative of return_line.p[15]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="159"/>
    </ScalarVariable>
    <!-- index 236 -->
    <ScalarVariable name="der(return_line.p[16])" valueReference="235" description="time derivative of return_line.p[16]" causality="local" variability="continuous" initial="calculated">
      <Real unit="Pa/s" derivative="160"/>
    </ScalarVariable>
    <!-- index 237 -->
    <ScalarVariable name="der(return_line.q[1])" valueReference="236" description="time derivative of return_line.q[1]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="161"/>
    </ScalarVariable>
    <!-- index 238 -->
    <ScalarVariable name="der(return_line.q[2])" valueReference="237" description="time derivative of return_line.q[2]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="162"/>
    </ScalarVariable>
    <!-- index 239 -->
    <ScalarVariable name="der(return_line.q[3])" valueReference="238" description="time derivative of return_line.q[3]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="163"/>
    </ScalarVariable>
    <!-- index 240 -->
    <ScalarVariable name="der(return_line.q[4])" valueReference="239" description="time derivative of return_line.q[4]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="164"/>
    </ScalarVariable>
    <!-- index 241 -->
    <ScalarVariable name="der(return_line.q[5])" valueReference="240" description="time derivative of return_line.q[5]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="165"/>
    </ScalarVariable>
    <!-- index 242 -->
    <ScalarVariable name="der(return_line.q[6])" valueReference="241" description="time derivative of return_line.q[6]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="166"/>
    </ScalarVariable>
    <!-- index 243 -->
    <ScalarVariable name="der(return_line.q[7])" valueReference="242" description="time derivative of return_line.q[7]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="167"/>
    </ScalarVariable>
    <!-- index 244 -->
    <ScalarVariable name="der(return_line.q[8])" valueReference="243" description="time derivative of return_line.q[8]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="168"/>
    </ScalarVariable>
    <!-- index 245 -->
    <ScalarVariable name="der(return_line.q[9])" valueReference="244" description="time derivative of return_line.q[9]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="169"/>
    </ScalarVariable>
    <!-- index 246 -->
    <ScalarVariable name="der(return_line.q[10])" valueReference="245" description="time derivative of return_line.q[10]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="170"/>
    </ScalarVariable>
    <!-- index 247 -->
    <ScalarVariable name="der(return_line.q[11])" valueReference="246" description="time derivative of return_line.q[11]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="171"/>
    </ScalarVariable>
    <!-- index 248 -->
    <ScalarVariable name="der(return_line.q[12])" valueReference="247" description="time derivative of return_line.q[12]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="172"/>
    </ScalarVariable>
    <!-- index 249 -->
    <ScalarVariable name="der(return_line.q[13])" valueReference="248" description="time derivative of return_line.q[13]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="173"/>
    </ScalarVariable>
    <!-- index 250 -->
    <ScalarVariable name="der(return_line.q[14])" valueReference="249" description="time derivative of return_line.q[14]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="174"/>
    </ScalarVariable>
    <!-- index 251 -->
    <ScalarVariable name="der(return_line.q[15])" valueReference="250" description="time derivative of return_line.q[15]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="175"/>
    </ScalarVariable>
    <!-- index 252 -->
    <ScalarVariable name="der(return_line.q[16])" valueReference="251" description="time derivative of return_line.q[16]" causality="local" variability="continuous" initial="calculated">
      <Real unit="m3/s2" derivative="176"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="112 113 114 115 116 117 118 119 120 121 122 123 124 125 126 127" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="5" dependencies="111" dependenciesKind="dependent"/>
      <Unknown index="6" dependencies="144" dependenciesKind="dependent"/>
      <Unknown index="7" dependencies="145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="8" dependencies="103" dependenciesKind="dependent"/>
      <Unknown index="9" dependencies="104" dependenciesKind="dependent"/>
      <Unknown index="10" dependencies="101" dependenciesKind="dependent"/>
      <Unknown index="11" dependencies="106" dependenciesKind="dependent"/>
      <Unknown index="12" dependencies="107" dependenciesKind="dependent"/>
      <Unknown index="13" dependencies="2 104 111 144" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="14" dependencies="108 145 146 147 148 149 150 151 152 153 154 155 156 157 158 159 160" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="15" dependencies="108" dependenciesKind="dependent"/>
      <Unknown index="16" dependencies="2 104 111 144" dependenciesKind="dependent dependent dependent dependent"/>
      <Unknown index="98" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="181"/>
      <Unknown index="182"/>
      <Unknown index="183"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
      <Unknown index="191"/>
      <Unknown index="192"/>
      <Unknown index="193"/>
      <Unknown index="194"/>
      <Unknown index="195"/>
      <Unknown index="196"/>
      <Unknown index="197"/>
      <Unknown index="198"/>
      <Unknown index="199"/>
      <Unknown index="200"/>
      <Unknown index="201"/>
      <Unknown index="202"/>
      <Unknown index="203"/>
      <Unknown index="204"/>
      <Unknown index="205"/>
      <Unknown index="206"/>
      <Unknown index="207"/>
      <Unknown index="208"/>
      <Unknown index="209"/>
      <Unknown index="210"/>
      <Unknown index="211"/>
      <Unknown index="212"/>
      <Unknown index="213"/>
      <Unknown index="214"/>
      <Unknown index="215"/>
      <Unknown index="216"/>
      <Unknown index="217"/>
      <Unknown index="218"/>
      <Unknown index="219"/>
      <Unknown index="220"/>
      <Unknown index="221"/>
      <Unknown index="222"/>
      <Unknown index="223"/>
      <Unknown index="224"/>
      <Unknown index="225"/>
      <Unknown index="226"/>
      <Unknown index="227"/>
      <Unknown index="228"/>
      <Unknown index="229"/>
      <Unknown index="230"/>
      <Unknown index="231"/>
      <Unknown index="232"/>
      <Unknown index="233"/>
      <Unknown index="234"/>
      <Unknown index="235"/>
      <Unknown index="236"/>
      <Unknown index="237"/>
      <Unknown index="238"/>
      <Unknown index="239"/>
      <Unknown index="240"/>
      <Unknown index="241"/>
      <Unknown index="242"/>
      <Unknown index="243"/>
      <Unknown index="244"/>
      <Unknown index="245"/>
      <Unknown index="246"/>
      <Unknown index="247"/>
      <Unknown index="248"/>
      <Unknown index="249"/>
      <Unknown index="250"/>
      <Unknown index="251"/>
      <Unknown index="252"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
      <Unknown index="13"/>
      <Unknown index="14"/>
      <Unknown index="15"/>
      <Unknown index="16"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="102"/>
      <Unknown index="103"/>
      <Unknown index="104"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="114"/>
      <Unknown index="115"/>
      <Unknown index="116"/>
      <Unknown index="117"/>
      <Unknown index="118"/>
      <Unknown index="119"/>
      <Unknown index="120"/>
      <Unknown index="121"/>
      <Unknown index="122"/>
      <Unknown index="123"/>
      <Unknown index="124"/>
      <Unknown index="125"/>
      <Unknown index="126"/>
      <Unknown index="127"/>
      <Unknown index="128"/>
      <Unknown index="129"/>
      <Unknown index="130"/>
      <Unknown index="131"/>
      <Unknown index="132"/>
      <Unknown index="133"/>
      <Unknown index="134"/>
      <Unknown index="135"/>
      <Unknown index="136"/>
      <Unknown index="137"/>
      <Unknown index="138"/>
      <Unknown index="139"/>
      <Unknown index="140"/>
      <Unknown index="141"/>
      <Unknown index="142"/>
      <Unknown index="143"/>
      <Unknown index="144"/>
      <Unknown index="145"/>
      <Unknown index="146"/>
      <Unknown index="147"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
      <Unknown index="150"/>
      <Unknown index="151"/>
      <Unknown index="152"/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="160"/>
      <Unknown index="161"/>
      <Unknown index="162"/>
      <Unknown index="163"/>
      <Unknown index="164"/>
      <Unknown index="165"/>
      <Unknown index="166"/>
      <Unknown index="167"/>
      <Unknown index="168"/>
      <Unknown index="169"/>
      <Unknown index="170"/>
      <Unknown index="171"/>
      <Unknown index="172"/>
      <Unknown index="173"/>
      <Unknown index="174"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="181"/>
      <Unknown index="182"/>
      <Unknown index="183"/>
      <Unknown index="184"/>
      <Unknown index="185"/>
      <Unknown index="186"/>
      <Unknown index="187"/>
      <Unknown index="188"/>
      <Unknown index="189"/>
      <Unknown index="190"/>
      <Unknown index="191"/>
      <Unknown index="192"/>
      <Unknown index="193"/>
      <Unknown index="194"/>
      <Unknown index="195"/>
      <Unknown index="196"/>
      <Unknown index="197"/>
      <Unknown index="198"/>
      <Unknown index="199"/>
      <Unknown index="200"/>
      <Unknown index="201"/>
      <Unknown index="202"/>
      <Unknown index="203"/>
      <Unknown index="204"/>
      <Unknown index="205"/>
      <Unknown index="206"/>
      <Unknown index="207"/>
      <Unknown index="208"/>
      <Unknown index="209"/>
      <Unknown index="210"/>
      <Unknown index="211"/>
      <Unknown index="212"/>
      <Unknown index="213"/>
      <Unknown index="214"/>
      <Unknown index="215"/>
      <Unknown index="216"/>
      <Unknown index="217"/>
      <Unknown index="218"/>
      <Unknown index="219"/>
      <Unknown index="220"/>
      <Unknown index="221"/>
      <Unknown index="222"/>
      <Unknown index="223"/>
      <Unknown index="224"/>
      <Unknown index="225"/>
      <Unknown index="226"/>
      <Unknown index="227"/>
      <Unknown index="228"/>
      <Unknown index="229"/>
      <Unknown index="230"/>
      <Unknown index="231"/>
      <Unknown index="232"/>
      <Unknown index="233"/>
      <Unknown index="234"/>
      <Unknown index="235"/>
      <Unknown index="236"/>
      <Unknown index="237"/>
      <Unknown index="238"/>
      <Unknown index="239"/>
      <Unknown index="240"/>
      <Unknown index="241"/>
      <Unknown index="242"/>
      <Unknown index="243"/>
      <Unknown index="244"/>
      <Unknown index="245"/>
      <Unknown index="246"/>
      <Unknown index="247"/>
      <Unknown index="248"/>
      <Unknown index="249"/>
      <Unknown index="250"/>
      <Unknown index="251"/>
      <Unknown index="252"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
