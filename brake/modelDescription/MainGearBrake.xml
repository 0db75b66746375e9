<?xml version="1.0" encoding="UTF-8"?>
<!--
  The one source of the MainGearBrake FMU's interface, in the format of the valve's
  modelDescription/BrakePressureServoValve.xml (its header comment documents it). The
  brake crate's build.rs runs the same generator (generator/, bpsv-generator) on it.

  States: `layout` names the brake's model::Layout constant of the state (brake/src/model/layout.rs).
  The equations and every value are documented in validation/COSIMULATION.md, "The compiled
  brake and wheel (MainGearBrake.fmu)".
-->
<Model modelName="MainGearBrake" modelIdentifier="MainGearBrake"
       version="0.1.0"
       description="Aircraft main-gear brake and wheel: pistons, return springs, wear adjuster and running clearance, heat-sink stack, housing and hose oil volume, Burckhardt tyre, the aircraft's share of mass and drag; coupled to the brake pressure servo valve through its rig piston (force) or its hydraulic brake port (p = c - Zc*q)">
  <DefaultExperiment startTime="0" stopTime="10" tolerance="1e-6" stepSize="1e-3"/>

  <Types>
    <Type name="Coupling" description="How the brake is coupled to the valve">
      <Item name="rig" value="1" description="the valve's rig piston is the brake's piston: inputs y_piston, v_piston, p_brake from the valve, outputs F_reaction, F_reaction_dot to its F_load"/>
      <Item name="port" value="2" description="the pistons, housing, hose and oil are here: input brake_port.c and parameter brake_port.Zc from the valve, outputs brake_port.p, brake_port.q to its inputs of the same names (p = c - Zc*q)"/>
    </Type>
    <Type name="Runway" description="Runway surface of the tyre's Burckhardt friction law">
      <Item name="dry" value="1" description="dry asphalt: c1 = 1.2801, c2 = 23.99, c3 = 0.52 (peak 1.17 at slip 0.17)"/>
      <Item name="wet" value="2" description="wet asphalt: c1 = 0.857, c2 = 33.822, c3 = 0.347 (peak 0.80 at slip 0.13)"/>
      <Item name="snow" value="3" description="snow: c1 = 0.1946, c2 = 94.129, c3 = 0.0646 (peak 0.19 at slip 0.06)"/>
      <Item name="icy" value="4" description="ice: c1 = 0.05, c2 = 306.39, c3 = 0 (rising to 0.05)"/>
    </Type>
  </Types>

  <Variables>
    <!-- inputs: rig coupling -->
    <Variable name="y_piston" type="Real" causality="input" variability="continuous" unit="m" displayUnit="mm" start="0" nominal="1e-3" description="coupling = rig: the valve's brake piston displacement (its output y_piston)"/>
    <Variable name="v_piston" type="Real" causality="input" variability="continuous" unit="m/s" start="0" nominal="1e-2" description="coupling = rig: the valve's brake piston velocity (its output v_piston)"/>
    <Variable name="p_brake" type="Real" causality="input" variability="continuous" unit="Pa" displayUnit="MPa" start="0" nominal="1e7" description="coupling = rig: the valve's brake chamber pressure (its output p_brake), for F_piston"/>
    <!-- inputs: port coupling -->
    <Variable name="brake_port.c" type="Real" causality="input" variability="continuous" unit="Pa" displayUnit="MPa" start="0" nominal="1e7" description="coupling = port: the wave arriving at the brake end of the valve's brake line (the valve's output brake_port.c)"/>

    <!-- outputs: coupling -->
    <Variable name="F_reaction" type="Real" causality="output" variability="continuous" unit="N" nominal="1e3" dependsOn="y_piston v_piston" description="coupling = rig: force of the return springs and the stack on the valve's piston against its stroke (the valve's F_load); 0 in port coupling"/>
    <Variable name="F_reaction_dot" type="Real" causality="output" variability="continuous" unit="N/s" nominal="1e5" dependsOn="y_piston v_piston" description="coupling = rig: rate of F_reaction at the held piston velocity (the valve's F_load derivative); 0 in port coupling"/>
    <Variable name="brake_port.p" type="Real" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1e7" dependsOn="housing.w pistons.y" description="coupling = port: pressure at the brake's inlet (to the valve's input brake_port.p); the valve's p_brake in rig coupling"/>
    <Variable name="brake_port.q" type="Real" causality="output" variability="continuous" unit="m3/s" displayUnit="L/min" nominal="1e-4" dependsOn="brake_port.c housing.w pistons.y" description="coupling = port: flow into the brake, (c - p)/Zc (to the valve's input brake_port.q); 0 in rig coupling"/>
    <!-- outputs: the wheel and the aircraft -->
    <Variable name="v" type="Real" causality="output" variability="continuous" unit="m/s" nominal="10" dependsOn="aircraft.v" description="aircraft ground speed"/>
    <Variable name="omega" type="Real" causality="output" variability="continuous" unit="rad/s" displayUnit="rpm" nominal="100" dependsOn="wheel.omega" description="wheel angular speed"/>
    <Variable name="x" type="Real" causality="output" variability="continuous" unit="m" nominal="100" dependsOn="aircraft.x" description="distance rolled since t = 0"/>
    <Variable name="slip" type="Real" causality="output" variability="continuous" unit="1" nominal="0.1" dependsOn="aircraft.v wheel.omega" description="longitudinal tyre slip (v - omega*R)/max(v, v_min)"/>
    <Variable name="wheel_speed" type="Real" causality="output" variability="continuous" unit="m/s" nominal="10" dependsOn="wheel.omega" description="wheel circumferential speed omega*R"/>
    <Variable name="a_wheel" type="Real" causality="output" variability="continuous" unit="m/s2" nominal="10" dependsOn="y_piston v_piston aircraft.v wheel.omega pistons.y pistons.v" description="wheel circumferential acceleration R*d(omega)/dt"/>
    <Variable name="F_clamp" type="Real" causality="output" variability="continuous" unit="N" nominal="1e4" dependsOn="y_piston v_piston pistons.y pistons.v" description="clamp force on the heat-sink stack"/>
    <Variable name="T_brake" type="Real" causality="output" variability="continuous" unit="N.m" nominal="1e3" dependsOn="y_piston v_piston wheel.omega pistons.y pistons.v" description="brake friction torque on the wheel"/>
    <Variable name="F_tyre" type="Real" causality="output" variability="continuous" unit="N" nominal="1e4" dependsOn="aircraft.v wheel.omega" description="longitudinal tyre force, positive decelerating the aircraft"/>
    <Variable name="F_piston" type="Real" causality="output" variability="continuous" unit="N" nominal="1e4" dependsOn="p_brake housing.w pistons.y" description="hydraulic force on the pistons, pistons.n*pistons.A*p_housing"/>
    <Variable name="E_brake" type="Real" causality="output" variability="continuous" unit="J" nominal="1e6" dependsOn="stack.E" description="energy dissipated in the heat sink (integral of T_brake*omega)"/>
    <Variable name="E_tyre" type="Real" causality="output" variability="continuous" unit="J" nominal="1e5" dependsOn="tyre.E" description="energy dissipated in tyre slip (integral of F_tyre*(v - omega*R))"/>
    <Variable name="E_drag" type="Real" causality="output" variability="continuous" unit="J" nominal="1e5" dependsOn="aircraft.E_drag" description="energy dissipated by aerodynamic drag (integral of F_drag*v)"/>
    <Variable name="E_kin" type="Real" causality="output" variability="continuous" unit="J" nominal="1e6" dependsOn="aircraft.v wheel.omega" description="kinetic energy of the aircraft share and the wheel, m*v^2/2 + J*omega^2/2"/>
    <!-- outputs: the pistons and the oil -->
    <Variable name="stroke" type="Real" causality="output" variability="continuous" unit="m" displayUnit="mm" nominal="1e-3" dependsOn="y_piston pistons.y" description="the pistons' displacement from the adjusters' stop (rig: the input y_piston)"/>
    <Variable name="stroke_rate" type="Real" causality="output" variability="continuous" unit="m/s" nominal="1e-2" dependsOn="v_piston pistons.v" description="the pistons' velocity (rig: the input v_piston)"/>
    <Variable name="p_housing" type="Real" causality="output" variability="continuous" unit="Pa" displayUnit="MPa" nominal="1e7" dependsOn="p_brake housing.w pistons.y" description="pressure on the pistons (rig: the input p_brake)"/>
    <Variable name="V_in" type="Real" causality="output" variability="continuous" unit="m3" nominal="1e-5" dependsOn="brake_port.V_in" description="coupling = port: oil volume that entered through the port (integral of brake_port.q)"/>
    <Variable name="V_leak" type="Real" causality="output" variability="continuous" unit="m3" nominal="1e-6" dependsOn="housing.V_leak" description="coupling = port: oil volume leaked to the drain past the piston seals"/>
    <Variable name="V_stored" type="Real" causality="output" variability="continuous" unit="m3" nominal="1e-5" dependsOn="housing.w" description="coupling = port: change since t = 0 of the stored volume (oil compressed plus pistons' displacement); V_in - V_leak"/>
    <Variable name="E_in" type="Real" causality="output" variability="continuous" unit="J" nominal="1e2" dependsOn="brake_port.E_in" description="coupling = port: hydraulic energy that entered through the port (integral of p*q)"/>

    <!-- selectors -->
    <Variable name="coupling" type="Enumeration" declaredType="Coupling" causality="parameter" variability="fixed" start="1" source="chosen: the rig coupling of cosim/master.py (Wheel.fmu's physics) is the default; port for the transport brake on the valve's brake line" description="1 = rig (the valve's piston, F_load), 2 = port (pistons and oil here, p = c - Zc*q)"/>
    <Variable name="runway" type="Enumeration" declaredType="Runway" causality="parameter" variability="fixed" start="1" source="Burckhardt's sets as cosim/Wheel.py has them (surface 1-4)" description="runway surface: 1 = dry, 2 = wet, 3 = snow, 4 = icy"/>

    <!-- the port -->
    <Variable name="brake_port.Zc" type="Real" causality="parameter" variability="fixed" unit="Pa.s/m3" start="4.19e10" min="1e6" max="1e14" source="the valve's calculated parameter brake_port.Zc for its default 1.5 m, 6 mm brake line (validation/COSIMULATION.md); set it from the valve" description="coupling = port: characteristic impedance of the valve's brake line"/>

    <!-- pistons -->
    <Variable name="pistons.n" type="Integer" causality="parameter" variability="fixed" start="7" min="1" max="32" source="chosen: one of the two independent sets of seven pistons of an A320-class main-gear brake (cosim/AircraftBrake.py n_pistons)" description="number of pistons fed by the port, moving together"/>
    <Variable name="pistons.A" type="Real" causality="parameter" variability="fixed" unit="m2" displayUnit="cm2" start="2.83e-3" min="1e-6" max="1e-1" source="chosen: 60 mm pistons, sized so that the valve's 10 MPa at full current locks the transport wheel on the wet runway (cosim/AircraftBrake.py A_piston)" description="area of one piston"/>
    <Variable name="pistons.m" type="Real" causality="parameter" variability="fixed" unit="kg" start="0.3" min="1e-3" max="100" source="chosen: a 60 mm piston with its insulator" description="mass of one piston"/>
    <Variable name="pistons.b" type="Real" causality="parameter" variability="fixed" unit="N.s/m" start="1e3" min="0" max="1e6" source="chosen: viscous seal friction of the order of the valve rig's actuator.B_seal" description="viscous seal friction of one piston"/>
    <Variable name="pistons.F_seal" type="Real" causality="parameter" variability="fixed" unit="N" start="200" min="0" max="1e5" source="chosen: Coulomb seal friction, a breakout of 0.07 MPa per piston" description="Coulomb seal friction of one piston, smoothed as F_seal*tanh(v/v_seal)"/>
    <Variable name="pistons.v_seal" type="Real" causality="parameter" variability="fixed" unit="m/s" start="1e-3" min="1e-6" max="1" source="chosen: the Coulomb friction's regularisation velocity, 1 mm/s" description="velocity scale of the Coulomb seal friction's tanh"/>
    <Variable name="pistons.F_return0" type="Real" causality="parameter" variability="fixed" unit="N" start="2000" min="0" max="1e6" source="chosen: per piston, retraction below 0.71 MPa (above the valve's 0.60 MPa at zero current)" description="return spring preload of one piston at the adjusters' stop (rig: the whole preload on the valve's piston)"/>
    <Variable name="pistons.k_return" type="Real" causality="parameter" variability="fixed" unit="N/m" start="2e5" min="0" max="1e9" source="chosen: per piston, 100 N more over the running clearance" description="return spring stiffness of one piston"/>
    <Variable name="pistons.clearance" type="Real" causality="parameter" variability="fixed" unit="m" displayUnit="mm" start="5e-4" min="0" max="0.02" source="chosen: running clearance kept by the wear adjusters" description="running clearance: stroke from the adjusters' stop to the stack"/>
    <Variable name="pistons.y_max" type="Real" causality="parameter" variability="fixed" unit="m" displayUnit="mm" start="0.025" min="1e-3" max="0.2" source="chosen: the adjusters' travel for wear; never reached" description="stroke limit"/>
    <!-- heat-sink stack -->
    <Variable name="stack.k" type="Real" causality="parameter" variability="fixed" unit="N/m" start="3e8" min="1e3" max="1e11" source="chosen: the heat sink compresses 0.61 mm under the full-current clamp force of 183 kN" description="stiffness of the heat-sink stack"/>
    <Variable name="stack.d" type="Real" causality="parameter" variability="fixed" unit="N.s/m" start="2e4" min="0" max="1e8" source="chosen: cosim/AircraftBrake.py d_stack" description="damping of the heat-sink stack"/>
    <Variable name="stack.n_faces" type="Integer" causality="parameter" variability="tunable" start="8" min="1" max="40" source="chosen: four rotors, eight friction faces (cosim/brake_port.py TRANSPORT_WHEEL)" description="number of friction faces; tunable"/>
    <Variable name="stack.mu" type="Real" causality="parameter" variability="tunable" unit="1" start="0.35" min="0" max="1" source="chosen: carbon on carbon (TRANSPORT_WHEEL mu_brake)" description="friction coefficient of the friction faces; tunable"/>
    <Variable name="stack.r_mean" type="Real" causality="parameter" variability="tunable" unit="m" start="0.17" min="0.01" max="1" source="chosen: the heat sink's mean friction radius (TRANSPORT_WHEEL r_mean)" description="mean friction radius; tunable"/>
    <!-- housing, hose and oil -->
    <Variable name="housing.V0" type="Real" causality="parameter" variability="fixed" unit="m3" displayUnit="cm3" start="2.5e-5" min="1e-8" max="1e-2" source="chosen: housing passages, piston cavities at the stop and the hose from the brake line's end (cosim/AircraftBrake.py V0)" description="oil volume of housing and hose with the pistons at the stop"/>
    <Variable name="housing.C_leak" type="Real" causality="parameter" variability="fixed" unit="m3/(s.Pa)" start="1e-14" min="0" max="1e-9" source="chosen: 0.1 cm3/s at 10 MPa past seven piston seals" description="leakage conductance to the drain"/>
    <Variable name="oil.beta" type="Real" causality="parameter" variability="fixed" unit="Pa" start="1.7e9" min="1e8" max="3e9" source="the valve's oil.beta (Table 1 of Zhang et al. 2021)" description="bulk modulus of the air-free liquid"/>
    <Variable name="oil.air_fraction" type="Real" causality="parameter" variability="fixed" unit="1" start="0.005" min="0" max="0.2" source="the valve's oil.air_fraction (chosen there: Simscape's isothermal liquid default)" description="volume fraction of entrained air at atmospheric pressure"/>
    <Variable name="oil.polytropic_index" type="Real" causality="parameter" variability="fixed" unit="1" start="1" min="1" max="1.4" source="the valve's oil.polytropic_index (isothermal)" description="polytropic index of the entrained air"/>
    <Variable name="oil.p_atm" type="Real" causality="parameter" variability="fixed" unit="Pa" start="101325" min="1e4" max="1e6" source="the valve's oil.p_atm (standard atmosphere)" description="absolute pressure of the gauge reference"/>
    <Variable name="oil.p_vapour" type="Real" causality="parameter" variability="fixed" unit="Pa" start="1000" min="0" max="5e4" source="the valve's oil.p_vapour" description="absolute vapour pressure of the oil"/>
    <!-- wheel and tyre -->
    <Variable name="wheel.R" type="Real" causality="parameter" variability="fixed" unit="m" start="0.56" min="0.05" max="2" source="chosen: rolling radius of a 46x17R20 main-gear tyre (TRANSPORT_WHEEL R)" description="rolling radius"/>
    <Variable name="wheel.J" type="Real" causality="parameter" variability="fixed" unit="kg.m2" start="30" min="0.01" max="1e4" source="chosen: tyre, wheel and the carbon rotors (TRANSPORT_WHEEL J)" description="moment of inertia of wheel, tyre and rotors"/>
    <Variable name="wheel.omega_eps" type="Real" causality="parameter" variability="fixed" unit="rad/s" start="0.5" min="1e-4" max="10" source="chosen: cosim/Wheel.py omega_eps; the brake torque fades as tanh(omega/omega_eps) so that the wheel does not turn backwards" description="angular speed below which the brake torque fades"/>
    <Variable name="tyre.v_min" type="Real" causality="parameter" variability="fixed" unit="m/s" start="1" min="0.01" max="10" source="chosen: cosim/Wheel.py v_min; the slip's denominator is at least this" description="speed below which the slip is regularised"/>
    <!-- the aircraft's share -->
    <Variable name="aircraft.m" type="Real" causality="parameter" variability="fixed" unit="kg" start="16000" min="1" max="1e6" source="chosen: an A320's 64.5 t maximum landing mass on its four braked main wheels (TRANSPORT_WHEEL m)" description="aircraft mass per braked wheel (also its normal load over g)"/>
    <Variable name="aircraft.g" type="Real" causality="parameter" variability="fixed" unit="m/s2" start="9.81" min="1" max="20" source="chosen: standard gravity, as cosim/Wheel.py" description="gravitational acceleration"/>
    <Variable name="aircraft.rho" type="Real" causality="parameter" variability="fixed" unit="kg/m3" start="1.225" min="0" max="2" source="chosen: ISA sea level air density" description="air density"/>
    <Variable name="aircraft.CdA" type="Real" causality="parameter" variability="fixed" unit="m2" start="4" min="0" max="1000" source="chosen: a quarter of the aircraft's drag area with spoilers out (TRANSPORT_WHEEL CdA)" description="drag area per braked wheel"/>
    <Variable name="aircraft.v0" type="Real" causality="parameter" variability="fixed" unit="m/s" start="70" min="0" max="150" source="chosen: touchdown speed of a transport aircraft (cosim/Wheel.py v0)" description="initial ground speed; the wheel starts rolling at v0/R"/>
    <!-- integrator -->
    <Variable name="solver.rtol" type="Real" causality="parameter" variability="tunable" unit="1" start="1e-6" min="1e-12" max="1e-2" source="chosen: DefaultExperiment tolerance" description="relative tolerance of the internal integrator; a value set with fmi2SetReal wins, else the tolerance of fmi2SetupExperiment (when defined) sets it; tunable"/>
    <Variable name="solver.max_steps" type="Integer" causality="parameter" variability="tunable" start="500000" min="1" max="100000000" source="chosen: as the valve's" description="largest number of integrator step attempts within one communication step; beyond it the step fails (fmi2Discard); tunable"/>
  </Variables>

  <States>
    <State name="aircraft.v" unit="m/s" nominal="10" layout="V" description="aircraft ground speed"/>
    <State name="wheel.omega" unit="rad/s" nominal="100" layout="OMEGA" description="wheel angular speed"/>
    <State name="aircraft.x" unit="m" nominal="100" layout="X" description="distance rolled"/>
    <State name="stack.E" unit="J" nominal="1e6" layout="E_BRAKE" description="energy dissipated in the heat sink"/>
    <State name="tyre.E" unit="J" nominal="1e5" layout="E_TYRE" description="energy dissipated in tyre slip"/>
    <State name="aircraft.E_drag" unit="J" nominal="1e5" layout="E_DRAG" description="energy dissipated by drag"/>
    <State name="housing.w" unit="m3" nominal="1e-5" layout="W" description="coupling = port: stored volume from p = 0, y = 0 (oil compressed in housing, hose and swept volume, plus the pistons' displacement); rests in rig coupling"/>
    <State name="pistons.y" unit="m" nominal="1e-4" layout="Y" description="coupling = port: the pistons' displacement from the adjusters' stop; rests in rig coupling"/>
    <State name="pistons.v" unit="m/s" nominal="1e-3" layout="VP" description="coupling = port: the pistons' velocity; rests in rig coupling"/>
    <State name="brake_port.V_in" unit="m3" nominal="1e-5" layout="V_IN" description="coupling = port: volume that entered through the port"/>
    <State name="housing.V_leak" unit="m3" nominal="1e-6" layout="V_LEAK" description="coupling = port: volume leaked to the drain"/>
    <State name="brake_port.E_in" unit="J" nominal="1e2" layout="E_IN" description="coupling = port: hydraulic energy that entered through the port"/>
  </States>
</Model>
