<?xml version="1.0" encoding="UTF-8"?>
<!--
  The one source of the FMU's interface. build.rs reads this file and generates
  (1) the Rust types the model and the FMI layer use (Parameters, Inputs, Outputs,
  value references, variable table with units, bounds and sources, state table) and
  (2) the FMI 2.0 modelDescription.xml, whose guid is a hash of this file.

  Format: a <Variable> per FMI variable, in value-reference order within its type.
    name         FMI name; "component.symbol" becomes field `symbol` of the
                 component's parameter struct (torque_motor.Kt -> params.torque_motor.Kt)
    type         Real | Integer | Boolean | Enumeration (declaredType names a <Type>)
    causality    parameter | input | output
    variability  fixed | tunable | continuous (parameters are fixed unless said; tunable
                 Real and Integer parameters may be set between steps and take effect
                 from that communication point on)
    unit, displayUnit, start, min, max, nominal   as in FMI 2.0
    source       where the value comes from: "Table 1", "Table 3", or "chosen: why"
    dependsOn    outputs only, space separated: the inputs with direct feedthrough and
                 the states the output is computed from (ModelStructure dependencies);
                 a state array is named whole (brake_line.p), by element
                 (brake_line.p[0]) or by a range of elements (brake_line.p[1..16])

  A <State> in <States> declares continuous states of the model, exposed as local
  variables with a derivative variable der(name) each, so that fmi2GetDirectionalDerivative
  gives the linearisation (state derivatives and outputs with respect to states and inputs).
    name         component.symbol
    unit, nominal, description   of the state; der(name) has the unit divided by s
    layout       where it lives in the model's state vector: for a single state the
                 model::Layout constant (THETA, OMEGA, ...), for an array a line group
                 (brake_p, brake_q, return_p, return_q)
    count        arrays only: number of elements, sized for the largest configuration
    first        arrays only: index of the first element (default 0); element first + k
                 is entry k of the group. Entries beyond the configured number of segments
                 are inactive: value 0, derivative 0, all partial derivatives 0.
  States and their derivatives follow all <Variable>s in value-reference order: every state
  in declaration order, then every derivative in the same order.
-->
<Model modelName="BrakePressureServoValve" modelIdentifier="BrakePressureServoValve"
       version="0.1.0"
       description="Two-stage jet-pipe brake pressure servo valve (TSBPSV) with brake actuator, brake and return lines and DBD relief valve (Zhang et al., Processes 2021, 9, 979)">
  <DefaultExperiment startTime="0" stopTime="3" tolerance="1e-6" stepSize="1e-3"/>

  <Types>
    <Type name="ValveType" description="Which power stage is simulated">
      <Item name="TSBPSV" value="1" description="two-stage valve with feedback channels at both spool ends (Eq 5)"/>
      <Item name="prototype" value="2" description="prototype valve with feedback spring, no end feedback channels (Eq 17)"/>
    </Type>
    <Type name="LoadType" description="What is at the far end of the brake line">
      <Item name="rig" value="1" description="the paper's test rig: the brake actuator (Eq 8-9) at the end of the lumped brake line, F_load the force of a coupled brake model on its piston"/>
      <Item name="port" value="2" description="a hydraulic port: the brake line is a transmission line (delay brake_port.T, impedance brake_port.Zc) ending at the importer's brake model, which answers p = c - Zc*q"/>
    </Type>
    <Type name="CommunicationPoints" description="How the integrator treats a communication point at which the inputs go on as they were">
      <Item name="interpolate" value="1" description="step past it at the size the error control chooses and report it from the dense output (order 3)"/>
      <Item name="land" value="2" description="shorten a step to end exactly on it"/>
    </Type>
  </Types>

  <Variables>
    <!-- inputs -->
    <Variable name="current" type="Real" causality="input" variability="continuous" unit="A" displayUnit="mA" start="0" min="-1" max="1" nominal="0.04" description="torque-motor control current (Eq 1)"/>
    <Variable name="p_supply" type="Real" causality="input" variability="continuous" unit="Pa" displayUnit="MPa" start="15e6" min="0" max="35e6" nominal="15e6" description="supply pressure at port P (ideal source, Table 3)"/>
    <Variable name="F_load" type="Real" causality="input" variability="continuous" unit="N" start="0" nominal="1000" description="external force on the brake piston against its stroke (Eq 9), from a coupled brake model"/>

    <!-- outputs -->
    <Variable name="p_brake" type="Real" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1e7" dependsOn="brake_line.p[1..16]" description="brake actuator chamber pressure (Eq 8)"/>
    <Variable name="p_port_B" type="Real" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1e7" dependsOn="brake_line.p[0]" description="pressure at the valve's brake port B (valve end of the brake line)"/>
    <Variable name="p_return" type="Real" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1e6" dependsOn="return_line.p[0]" description="return pressure at the valve's port H (Eq 5 feedback channel)"/>
    <Variable name="p_relief" type="Real" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1e6" dependsOn="return_line.p[1..16]" description="pressure at the relief valve inlet (Eq 10)"/>
    <Variable name="p_pilot" type="Real" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1e7" dependsOn="jet_pipe.p_L" description="jet-pipe amplifier load pressure pL (Eq 4)"/>
    <Variable name="x_spool" type="Real" causality="output" variability="continuous" unit="m" displayUnit="mm" nominal="1e-4" dependsOn="spool.x" description="power-spool displacement xv, positive opens P1 to B (Eq 5)"/>
    <Variable name="theta" type="Real" causality="output" variability="continuous" unit="rad" displayUnit="deg" nominal="1e-3" dependsOn="torque_motor.theta" description="armature / jet-pipe deflection angle (Eq 2)"/>
    <Variable name="y_piston" type="Real" causality="output" variability="continuous" unit="m" displayUnit="mm" nominal="1e-2" dependsOn="actuator.y" description="brake piston displacement (Eq 9)"/>
    <Variable name="v_piston" type="Real" causality="output" variability="continuous" unit="m/s" nominal="0.1" dependsOn="actuator.v" description="brake piston velocity (Eq 9)"/>
    <Variable name="Q_brake" type="Real" causality="output" variability="continuous" unit="m3/s" displayUnit="L/min" nominal="1e-4" dependsOn="p_supply spool.x brake_line.p[0] return_line.p[0]" description="load flow QL through the metering edges into port B, positive from P1 (Eq 7)"/>
    <Variable name="Q_relief" type="Real" causality="output" variability="continuous" unit="m3/s" displayUnit="L/min" nominal="1e-5" dependsOn="relief_valve.x return_line.p[1..16]" description="flow through the relief valve cone to tank (Eq 10)"/>
    <Variable name="x_relief" type="Real" causality="output" variability="continuous" unit="m" displayUnit="mm" nominal="1e-4" dependsOn="relief_valve.x" description="relief valve cone lift xj (Eq 13)"/>
    <Variable name="Q_supply" type="Real" causality="output" variability="continuous" unit="m3/s" displayUnit="L/min" nominal="1e-4" dependsOn="p_supply spool.x brake_line.p[0] return_line.p[0]" description="flow drawn from the supply: jet nozzle, metering edge P1-B and leakage"/>

    <!-- selector -->
    <Variable name="valve" type="Enumeration" declaredType="ValveType" causality="parameter" variability="fixed" start="1" source="Section 5.3: the TSBPSV and the prototype compared in Figure 11" description="power stage: 1 = TSBPSV (Eq 5), 2 = prototype (Eq 17)"/>

    <!-- parameters: filled in by the model (see validation/MODEL.md) -->
    <Variable name="oil.rho" type="Real" causality="parameter" variability="fixed" unit="kg/m3" start="850" min="500" max="1200" source="chosen: MIL-PRF-5606 class aviation oil, about 850 kg/m3 at 40 degC" description="oil density"/>
    <Variable name="oil.beta" type="Real" causality="parameter" variability="fixed" unit="Pa" start="1.7e9" min="1e8" max="3e9" source="Table 1 (E)" description="bulk modulus of the air-free liquid (beta in Eq 4, 8, 10, 12; with entrained air the effective bulk modulus falls at low pressure, validation/MODEL.md)"/>
    <Variable name="oil.nu" type="Real" causality="parameter" variability="fixed" unit="m2/s" start="1.4e-5" min="1e-7" max="1e-3" source="chosen: MIL-PRF-5606 class oil, about 14 mm2/s at 40 degC" description="kinematic viscosity; mu = rho*nu in Eq 15 and the line friction"/>
    <Variable name="oil.air_fraction" type="Real" causality="parameter" variability="fixed" unit="1" start="0.005" min="0" max="0.2" source="chosen: 0.5 % entrained (undissolved) air at atmospheric pressure, the default of Simscape's isothermal liquid; 0.1-1 % is typical of bled aircraft systems (validation/MODEL.md, Air release and cavitation)" description="volume fraction of entrained air in the oil at atmospheric pressure; its bubbles set the compliance at low pressure (0: the constant bulk modulus beta)"/>
    <Variable name="oil.polytropic_index" type="Real" causality="parameter" variability="fixed" unit="1" start="1" min="1" max="1.4" source="chosen: isothermal (1), as Simscape's isothermal liquid; 1.4 for adiabatic bubbles" description="polytropic index n of the entrained air: bubble volume proportional to (partial air pressure)^(-1/n)"/>
    <Variable name="oil.p_atm" type="Real" causality="parameter" variability="fixed" unit="Pa" start="101325" min="1e4" max="1e6" source="chosen: standard atmosphere, the absolute pressure of the tank (gauge 0) at which air_fraction is given" description="absolute pressure of the gauge reference: absolute pressure = gauge pressure + p_atm"/>
    <Variable name="oil.p_vapour" type="Real" causality="parameter" variability="fixed" unit="Pa" start="1000" min="0" max="5e4" source="chosen: upper bound for a MIL-PRF-5606 class mineral oil at 40 degC (its light fractions; data sheets give well below 1 kPa)" description="absolute vapour pressure of the oil: the bubbles hold vapour at p_vapour and grow without bound as the pressure falls to it (column separation)"/>
    <Variable name="torque_motor.Kt" type="Real" causality="parameter" variability="fixed" unit="N.m/A" start="0.9" min="0" source="Table 1" description="electromagnetic torque coefficient (Eq 1)"/>
    <Variable name="torque_motor.Ja" type="Real" causality="parameter" variability="fixed" unit="kg.m2" start="5.5e-7" min="1e-9" max="1e-3" source="Table 1" description="moment of inertia of the armature / jet-pipe assembly (Eq 2)"/>
    <Variable name="torque_motor.Ba" type="Real" causality="parameter" variability="fixed" unit="N.m.s/rad" start="0.005" min="0" max="1" source="Table 1" description="viscous damping of the armature (Eq 2)"/>
    <Variable name="torque_motor.Ka" type="Real" causality="parameter" variability="fixed" unit="N.m/rad" start="21.5" min="0" max="1000" source="Table 1" description="spring-tube stiffness (Eq 2)"/>
    <Variable name="torque_motor.Km" type="Real" causality="parameter" variability="fixed" unit="N.m/rad" start="13.1" min="0" max="1000" source="Table 1" description="magnetic spring stiffness (Eq 1); Ka - Km must stay positive"/>
    <Variable name="torque_motor.i_max" type="Real" causality="parameter" variability="fixed" unit="A" start="0.05" min="1e-3" max="1" source="chosen: 25 % above the paper's largest current (40 mA)" description="rated current; beyond it the magnetic circuit saturates smoothly"/>
    <Variable name="torque_motor.theta_max" type="Real" causality="parameter" variability="fixed" unit="rad" start="0.01" min="1e-4" max="0.1" source="chosen: armature to pole-piece gap of about 0.1 mm at 10 mm" description="angle at which the armature meets the pole pieces (travel stop)"/>
    <Variable name="jet_pipe.kq" type="Real" causality="parameter" variability="fixed" unit="m2/s" start="0.02" min="0" max="10" source="Table 1 (K_q; unit garbled in the extraction, m2/s from Eq 3)" description="flow gain of the jet-pipe amplifier per unit jet displacement at p_ref (Eq 3)"/>
    <Variable name="jet_pipe.kc" type="Real" causality="parameter" variability="fixed" unit="m3/(s.Pa)" start="6e-13" min="1e-16" max="1e-9" source="Table 1 (K_c)" description="flow-pressure coefficient of the jet-pipe amplifier at p_ref (Eq 3)"/>
    <Variable name="jet_pipe.r" type="Real" causality="parameter" variability="fixed" unit="m" start="0.045" min="1e-3" max="0.2" source="chosen: gives about 10 MPa brake pressure at 40 mA and 15 MPa supply" description="jet-pipe length from the pivot to the nozzle (Eq 3)"/>
    <Variable name="jet_pipe.Vcv" type="Real" causality="parameter" variability="fixed" unit="m3" start="1.9e-7" min="1e-9" max="1e-4" source="Table 1 mantissa; exponent chosen (the extracted 1.9e-4 m3 is 190 cm3, impossible for a spool end chamber)" description="volume of the receiver / spool end chambers (Eq 4)"/>
    <Variable name="jet_pipe.p_ref" type="Real" causality="parameter" variability="fixed" unit="Pa" start="15e6" min="1e6" max="35e6" source="Table 3: supply pressure at which Table 1 gives kq and kc" description="reference supply pressure for kq and kc"/>
    <Variable name="jet_pipe.recovery" type="Real" causality="parameter" variability="fixed" unit="1" start="0.8" min="0.1" max="1" source="chosen: typical pressure recovery of a jet-pipe receiver" description="largest blocked load pressure as a fraction of supply pressure"/>
    <Variable name="jet_pipe.d_nozzle" type="Real" causality="parameter" variability="fixed" unit="m" start="0.25e-3" min="1e-5" max="2e-3" source="chosen: typical jet-pipe nozzle diameter" description="jet nozzle diameter (flow Qs of Eq 16)"/>
    <Variable name="jet_pipe.Cd_nozzle" type="Real" causality="parameter" variability="fixed" unit="1" start="0.8" min="0.1" max="1" source="chosen: well-rounded nozzle" description="discharge coefficient of the jet nozzle"/>
    <Variable name="spool.A1" type="Real" causality="parameter" variability="fixed" unit="m2" start="1.93e-5" min="1e-7" max="1e-3" source="Table 1" description="spool end area on which the pilot pressure acts (Eq 4, 5)"/>
    <Variable name="spool.A2" type="Real" causality="parameter" variability="fixed" unit="m2" start="1.25e-5" min="0" max="1e-3" source="Table 1" description="area of the feedback channels at both spool ends (Eq 5)"/>
    <Variable name="spool.Mv" type="Real" causality="parameter" variability="fixed" unit="kg" start="5e-3" min="1e-5" max="1" source="chosen: steel spool of 5 mm diameter and about 30 mm length" description="mass of the power spool (Eq 5)"/>
    <Variable name="spool.Bv" type="Real" causality="parameter" variability="fixed" unit="N.s/m" start="30" min="0" max="1e4" source="chosen: viscous friction plus transient flow force (damping length)" description="damping coefficient of the power spool (Eq 5)"/>
    <Variable name="spool.K" type="Real" causality="parameter" variability="fixed" unit="N/m" start="6e4" min="0" max="1e7" source="Table 1: 0.06, read as N/um (the extraction shows N/m); Table 1's Kf = 0.0124 read the same way is the steady flow force computed from the edges (validation/MODEL.md)" description="spool spring stiffness (Eq 5)"/>
    <Variable name="spool.x_v0" type="Real" causality="parameter" variability="fixed" unit="m" start="1e-4" min="0" max="0.01" source="chosen: Table 1 value lost; 6 N preload, brake pressure rises from about 0.3 MPa pilot pressure" description="initial compression of the spool spring (Eq 5)"/>
    <Variable name="spool.W" type="Real" causality="parameter" variability="fixed" unit="m" start="2.5e-3" min="1e-4" max="0.1" source="chosen: two metering slots of 1.25 mm (about 9 L/min at 7 MPa across the edge at full travel); with the computed flow forces gives the measured 5 % overshoot at 40 mA (validation/MODEL.md)" description="area gradient of the metering edges (Eq 6, 7)"/>
    <Variable name="spool.Cd" type="Real" causality="parameter" variability="fixed" unit="1" start="0.61" min="0.1" max="1" source="chosen: sharp-edged spool port" description="discharge coefficient of the metering edges (Eq 6, 7)"/>
    <Variable name="spool.Cv" type="Real" causality="parameter" variability="fixed" unit="1" start="0.98" min="0.5" max="1" source="chosen: velocity coefficient of a sharp-edged orifice (Merritt 1967, 4.7)" description="velocity coefficient of the metering jets (steady flow force)"/>
    <Variable name="spool.jet_angle" type="Real" causality="parameter" variability="fixed" unit="rad" start="1.204" min="0" max="1.5708" source="von Mises: 69 deg for a sharp edge with negligible radial clearance (Merritt 1967, 4.7)" description="angle of the metering jets to the spool axis (steady flow force)"/>
    <Variable name="spool.underlap" type="Real" causality="parameter" variability="fixed" unit="m" start="2e-6" min="0" max="1e-4" source="chosen: small underlap of a pressure-control spool, makes the closed valve well posed" description="underlap of each metering edge at null"/>
    <Variable name="spool.x_max" type="Real" causality="parameter" variability="fixed" unit="m" start="0.8e-3" min="1e-5" max="0.01" source="chosen: spool travel of a two-stage servo valve of this size (0.3 to 1 mm); steps below 40 mA stay off the stop" description="spool travel stop, both directions"/>
    <Variable name="spool.dp_tr" type="Real" causality="parameter" variability="fixed" unit="Pa" start="5e4" min="1" max="1e6" source="chosen: laminar-turbulent transition of the metering orifice (critical Reynolds number about 10)" description="pressure drop below which the metering flow turns laminar (Eq 7 regularised)"/>
    <Variable name="actuator.Ag" type="Real" causality="parameter" variability="fixed" unit="m2" start="6.15e-4" min="1e-6" max="0.1" source="Table 1" description="effective piston area of the brake actuator (Eq 8, 9)"/>
    <Variable name="actuator.Cb" type="Real" causality="parameter" variability="fixed" unit="m3/(s.Pa)" start="2.38e-13" min="0" max="1e-9" source="Table 1" description="leakage coefficient of the brake actuator (Eq 8)"/>
    <Variable name="actuator.Vgb" type="Real" causality="parameter" variability="fixed" unit="m3" start="2e-4" min="1e-7" max="1e-2" source="Table 1" description="brake cavity: actuator chamber plus brake line (Eq 8); the line's own volume is taken out of it"/>
    <Variable name="actuator.Mg" type="Real" causality="parameter" variability="fixed" unit="kg" start="13.1" min="1e-3" max="1000" source="Table 1" description="moving mass of the actuator piston and load (Eq 9)"/>
    <Variable name="actuator.Bg" type="Real" causality="parameter" variability="tunable" unit="N.s/m" start="50" min="0" max="1e6" source="Table 1 and Table 3 (load damping)" description="viscous damping of the actuator piston (Eq 9); tunable"/>
    <Variable name="actuator.B_seal" type="Real" causality="parameter" variability="tunable" unit="N.s/m" start="3000" min="0" max="1e6" source="chosen: viscous friction of the piston and rod seals of a 28 mm cylinder (order 1e3 to 1e4 N.s/m); the paper's Bg is the load damping of Table 3 alone" description="viscous seal friction of the actuator piston, added to Bg in Eq 9; tunable"/>
    <Variable name="actuator.Kg" type="Real" causality="parameter" variability="tunable" unit="N/m" start="1e6" min="0" max="1e9" source="Table 1 and Table 3 (load stiffness)" description="load spring stiffness on the actuator piston (Eq 9); tunable"/>
    <Variable name="actuator.y_max" type="Real" causality="parameter" variability="fixed" unit="m" start="0.03" min="1e-3" max="1" source="chosen: brake actuator stroke" description="piston stroke; end stops at 0 and y_max"/>
    <Variable name="brake_line.d" type="Real" causality="parameter" variability="fixed" unit="m" start="0.006" min="1e-3" max="0.05" source="Table 3" description="inner diameter of the brake line"/>
    <Variable name="brake_line.L" type="Real" causality="parameter" variability="fixed" unit="m" start="1.5" min="0.01" max="100" source="Table 3" description="length of the brake line"/>
    <Variable name="brake_line.V_port" type="Real" causality="parameter" variability="fixed" unit="m3" start="2e-6" min="1e-8" max="1e-4" source="chosen: internal passages of the valve's port B" description="volume at the valve end of the brake line"/>
    <Variable name="return_line.d" type="Real" causality="parameter" variability="fixed" unit="m" start="0.006" min="1e-3" max="0.05" source="Table 3" description="inner diameter of the return line"/>
    <Variable name="return_line.L" type="Real" causality="parameter" variability="fixed" unit="m" start="1.01" min="0.01" max="100" source="Table 3" description="length of the return line"/>
    <Variable name="return_line.V_port" type="Real" causality="parameter" variability="fixed" unit="m3" start="2e-6" min="1e-8" max="1e-4" source="chosen: internal passages of the valve's port H" description="volume at the valve end of the return line"/>
    <Variable name="relief_valve.p_set" type="Real" causality="parameter" variability="tunable" unit="Pa" start="0.6e6" min="1e4" max="5e6" source="Table 3 (back pressure)" description="return back pressure held at the quiescent flow; sets the spring preload x_j0; tunable (the preload is recomputed)"/>
    <Variable name="relief_valve.D" type="Real" causality="parameter" variability="fixed" unit="m" start="6e-3" min="1e-4" max="0.05" source="chosen: seat of a size-6 DBD cartridge" description="diameter of the relief valve port (Eq 11)"/>
    <Variable name="relief_valve.alpha" type="Real" causality="parameter" variability="fixed" unit="rad" start="0.35" min="0.05" max="1.5" source="chosen: 20 deg cone half angle" description="cone half angle (Eq 11)"/>
    <Variable name="relief_valve.Cdj" type="Real" causality="parameter" variability="fixed" unit="1" start="0.7" min="0.1" max="1" source="chosen: poppet seat" description="discharge coefficient of the relief valve (Eq 10)"/>
    <Variable name="relief_valve.Aj" type="Real" causality="parameter" variability="fixed" unit="m2" start="2.83e-5" min="1e-7" max="1e-3" source="chosen: seat area pi*D^2/4" description="area on which the control pressure acts (Eq 12, 13)"/>
    <Variable name="relief_valve.Mj" type="Real" causality="parameter" variability="fixed" unit="kg" start="5e-3" min="1e-5" max="1" source="chosen: cone and spring share" description="mass of the moving parts of the relief valve (Eq 13)"/>
    <Variable name="relief_valve.Bj" type="Real" causality="parameter" variability="fixed" unit="N.s/m" start="5" min="0" max="1e4" source="chosen: viscous friction of the cone guide" description="damping coefficient of the relief valve (Eq 13)"/>
    <Variable name="relief_valve.Kj" type="Real" causality="parameter" variability="fixed" unit="N/m" start="4e3" min="1" max="1e6" source="chosen: pressure override about 0.3 MPa at full lift" description="pressure-regulating spring stiffness (Eq 13)"/>
    <Variable name="relief_valve.ks" type="Real" causality="parameter" variability="fixed" unit="N/(m.Pa)" start="8.5e-3" min="0" max="1" source="chosen: 2*Cdj*pi*D*sin(alpha)*cos(alpha)" description="steady flow-force coefficient of the cone (Eq 13)"/>
    <Variable name="relief_valve.x_max" type="Real" causality="parameter" variability="fixed" unit="m" start="1.5e-3" min="1e-5" max="0.01" source="chosen: limit slot" description="largest cone lift, set by the limit slot"/>
    <Variable name="relief_valve.Vh" type="Real" causality="parameter" variability="fixed" unit="m3" start="2e-6" min="1e-8" max="1e-3" source="chosen: relief valve inlet chamber" description="volume at the relief valve inlet (Eq 10)"/>
    <Variable name="relief_valve.Vcj" type="Real" causality="parameter" variability="fixed" unit="m3" start="1e-7" min="1e-9" max="1e-4" source="chosen: control chamber below the cone" description="control chamber volume (Eq 12)"/>
    <Variable name="relief_valve.delta" type="Real" causality="parameter" variability="fixed" unit="m" start="0.5e-3" min="1e-5" max="5e-3" source="chosen: damping orifice; 0.6 mm leaves the cone and return line unstable at 830 Hz" description="damping orifice diameter (Eq 15)"/>
    <Variable name="relief_valve.l" type="Real" causality="parameter" variability="fixed" unit="m" start="5e-3" min="1e-4" max="0.1" source="chosen: damping orifice" description="damping orifice length (Eq 15)"/>
    <Variable name="relief_valve.dp_tr" type="Real" causality="parameter" variability="fixed" unit="Pa" start="2e4" min="1" max="1e6" source="chosen: laminar-turbulent transition at the seat" description="pressure drop below which the seat flow turns laminar"/>
    <Variable name="prototype.Mc" type="Real" causality="parameter" variability="fixed" unit="kg" start="8e-3" min="1e-5" max="1" source="chosen: prototype spool with stepped feedback shoulder" description="mass of the prototype spool (Eq 17)"/>
    <Variable name="prototype.Bc" type="Real" causality="parameter" variability="fixed" unit="N.s/m" start="10" min="0" max="1e4" source="chosen" description="damping coefficient of the prototype spool (Eq 17)"/>
    <Variable name="prototype.Kc" type="Real" causality="parameter" variability="fixed" unit="N/m" start="500" min="0" max="1e6" source="chosen: soft centring springs" description="centring spring stiffness, each end (Eq 17)"/>
    <Variable name="prototype.Kfg" type="Real" causality="parameter" variability="fixed" unit="N/m" start="850" min="0" max="1e6" source="Table 1 K_d = 8.5e-4, read as N/um like Kf and K; used by no TSBPSV equation, so taken as the prototype's feedback spring" description="feedback spring stiffness between armature and spool (Eq 17)"/>
    <Variable name="prototype.r_f" type="Real" causality="parameter" variability="fixed" unit="m" start="0.005" min="1e-3" max="0.1" source="chosen: feedback spring length; with Ac gives the measured 20 % overshoot" description="feedback spring length from the armature pivot to the spool (r in Eq 17)"/>
    <Variable name="prototype.Ac" type="Real" causality="parameter" variability="fixed" unit="m2" start="1.5e-5" min="1e-7" max="1e-3" source="chosen: brake pressure feedback shoulder of the prototype; with r_f gives the measured 20 % overshoot" description="area on which the brake pressure feeds back (Eq 17)"/>
    <Variable name="prototype.A_h" type="Real" causality="parameter" variability="fixed" unit="m2" start="2.5e-6" min="0" max="1e-3" source="chosen: unbalanced return-pressure area, the positive feedback the paper blames for the steady error" description="area on which the return pressure pushes the prototype spool open"/>

    <Variable name="solver.rtol" type="Real" causality="parameter" variability="tunable" unit="1" start="1e-6" min="1e-12" max="1e-2" source="chosen: DefaultExperiment tolerance" description="relative tolerance of the internal integrator; a value set with fmi2SetReal wins, else the tolerance of fmi2SetupExperiment (when defined) sets it; tunable"/>
    <Variable name="solver.communication_points" type="Enumeration" declaredType="CommunicationPoints" causality="parameter" variability="fixed" start="1" source="chosen: interpolate costs the same for any communication step; land gives step-end accuracy at every point" description="communication points with continuous inputs: 1 = step past and interpolate, 2 = land on each (points where inputs change are always landed on)"/>
    <Variable name="solver.max_steps" type="Integer" causality="parameter" variability="tunable" start="500000" min="1" max="100000000" source="chosen: far above the 5 000 steps of the paper's longest experiment" description="largest number of integrator step attempts within one communication step; beyond it the step fails (fmi2Discard); tunable"/>
    <Variable name="return_line.segments" type="Integer" causality="parameter" variability="fixed" start="4" min="1" max="16" source="chosen: convergence study in validation/MODEL.md" description="number of lumped segments of the return line"/>
    <Variable name="brake_line.segments" type="Integer" causality="parameter" variability="fixed" start="4" min="1" max="16" source="chosen: convergence study in validation/MODEL.md" description="number of lumped segments of the brake line"/>

    <!-- the hydraulic brake port (load = port; validation/MODEL.md, Brake port) -->
    <Variable name="load" type="Enumeration" declaredType="LoadType" causality="parameter" variability="fixed" start="1" source="chosen: the paper's rig by default; port couples the importer's own brake model by pressure and flow" description="far end of the brake line: 1 = rig (the actuator of Eq 8-9, F_load its input), 2 = port (transmission line to the importer's brake model: brake_port.p, brake_port.q in, brake_port.c out)"/>
    <Variable name="brake_line.p_wave" type="Real" causality="parameter" variability="fixed" unit="Pa" displayUnit="MPa" start="5e6" min="0" max="35e6" source="chosen: middle of the brake pressure range 0.6-10 MPa; the entrained air's compliance is small above about 2 MPa" description="gauge pressure at which the port's transmission line takes the oil's effective bulk modulus for its wave speed and impedance (load = port)"/>
    <Variable name="brake_port.p" type="Real" causality="input" variability="continuous" unit="Pa" displayUnit="MPa" start="0" min="-101325" max="1e8" nominal="1e7" description="gauge pressure at the brake's inlet, from the importer's brake model (load = port; ignored for rig)"/>
    <Variable name="brake_port.q" type="Real" causality="input" variability="continuous" unit="m3/s" displayUnit="L/min" start="0" min="-1e-2" max="1e-2" nominal="1e-5" description="flow from the brake line into the brake, from the importer's brake model (load = port; ignored for rig)"/>
    <Variable name="brake_port.c" type="Real" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1e7" dependsOn="" description="wave the brake line delivers at the brake end: the brake's inlet pressure is p = c - Zc*q (load = port; 0 for rig)"/>
    <Variable name="brake_port.Zc" type="Real" causality="calculatedParameter" variability="fixed" unit="Pa.s/m3" nominal="1e10" source="validation/MODEL.md, Brake port: Zc = rho*a/A, a = sqrt(K(p_wave)/rho)" description="characteristic impedance of the brake line as a transmission line"/>
    <Variable name="brake_port.T" type="Real" causality="calculatedParameter" variability="fixed" unit="s" displayUnit="ms" nominal="1e-3" source="validation/MODEL.md, Brake port: T = L/a" description="wave delay of the brake line, brake_line.L over the wave speed; the exchange is exact for communication steps up to T"/>
  </Variables>

  <!-- Connectors, written as terminalsAndIcons/terminalsAndIcons.xml (FMI 3.0 format) in
       both FMUs: <Terminal name matchingRule [kind] [description]> with a <Member variable
       [member] kind="signal|inflow|outflow"> per input or output. -->
  <Terminals>
    <Terminal name="brake_port" matchingRule="plug" kind="_bpsv.HydraulicTransmissionLine" description="hydraulic port at the brake end of the brake line (load = port): the brake answers p = c - Zc*q, Zc and the delay T are brake_port.Zc and brake_port.T">
      <Member variable="brake_port.p" member="p" kind="signal"/>
      <Member variable="brake_port.q" member="q" kind="inflow"/>
      <Member variable="brake_port.c" member="c" kind="signal"/>
    </Terminal>
    <Terminal name="torque_motor" matchingRule="plug" kind="_bpsv.ControlCurrent" description="the servo amplifier's control current into the torque-motor coils">
      <Member variable="current" member="i" kind="signal"/>
    </Terminal>
    <Terminal name="supply" matchingRule="plug" kind="_bpsv.PressureSource" description="the hydraulic supply at port P (ideal pressure source)">
      <Member variable="p_supply" member="p" kind="signal"/>
      <Member variable="Q_supply" member="q" kind="outflow"/>
    </Terminal>
    <Terminal name="piston" matchingRule="plug" kind="_bpsv.TranslationalForce" description="the rig's brake piston (load = rig): the force of a coupled brake model against its stroke, and the piston's motion">
      <Member variable="F_load" member="f" kind="signal"/>
      <Member variable="y_piston" member="s" kind="signal"/>
      <Member variable="v_piston" member="v" kind="signal"/>
    </Terminal>
  </Terminals>

  <States>
    <State name="torque_motor.theta" unit="rad" nominal="1e-3" layout="THETA" description="armature / jet-pipe deflection angle (Eq 2)"/>
    <State name="torque_motor.omega" unit="rad/s" nominal="1" layout="OMEGA" description="armature angular velocity (Eq 2)"/>
    <State name="jet_pipe.p_L" unit="Pa" nominal="1e6" layout="P_PILOT" description="jet-pipe amplifier load pressure pL (Eq 4)"/>
    <State name="spool.x" unit="m" nominal="1e-5" layout="X_SPOOL" description="power-spool displacement xv (prototype: xc, Eq 17), positive opens P1 to B (Eq 5)"/>
    <State name="spool.v" unit="m/s" nominal="1e-2" layout="V_SPOOL" description="power-spool velocity (Eq 5, 17)"/>
    <State name="actuator.y" unit="m" nominal="1e-3" layout="Y_PISTON" description="brake piston displacement (Eq 9)"/>
    <State name="actuator.v" unit="m/s" nominal="1e-2" layout="V_PISTON" description="brake piston velocity (Eq 9)"/>
    <State name="relief_valve.x" unit="m" nominal="1e-5" layout="X_RELIEF" description="relief valve cone lift xj (Eq 13)"/>
    <State name="relief_valve.v" unit="m/s" nominal="1e-2" layout="V_RELIEF" description="relief valve cone velocity (Eq 13)"/>
    <State name="relief_valve.p_cj" unit="Pa" nominal="1e5" layout="P_CONTROL" description="relief valve control chamber pressure pcj (Eq 12)"/>
    <State name="brake_line.p" unit="Pa" nominal="1e6" layout="brake_p" count="17" first="0" description="brake-line node pressures, p[0] at port B, p[brake_line.segments] the actuator chamber"/>
    <State name="brake_line.q" unit="m3/s" nominal="1e-5" layout="brake_q" count="16" first="1" description="brake-line segment flows, q[k] from node k-1 to node k"/>
    <State name="return_line.p" unit="Pa" nominal="1e5" layout="return_p" count="17" first="0" description="return-line node pressures, p[0] at port H, p[return_line.segments] the relief valve inlet"/>
    <State name="return_line.q" unit="m3/s" nominal="1e-6" layout="return_q" count="16" first="1" description="return-line segment flows, q[k] from node k-1 to node k"/>
  </States>
</Model>
