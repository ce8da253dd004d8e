<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="PumaPlant" instantiationToken="{8c4e2a3e-5d1b-4a6f-9c3e-1b2a7d5e6f06}" description="PUMA 560 arm (rtb/Corke-Armstrong parameters, recursive Newton-Euler) with payload, Table 1 actuator limits and injectable actuator faults" version="0.1.0" generationTool="fmi3-export 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="PumaPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="PumaPlant" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="true" providesAdjointDerivatives="true" providesPerElementDependencies="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="m"><BaseUnit m="1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Angle" unit="rad"/>
    <Float64Type name="AngularVelocity" unit="rad/s"/>
    <Float64Type name="AngularAcceleration" unit="rad/s2"/>
    <Float64Type name="Torque" unit="N.m"/>
    <Float64Type name="Mass" unit="kg"/>
    <Float64Type name="Time" unit="s"/>
    <Float64Type name="Rate" unit="1/s"/>
    <Float64Type name="Position" unit="m"/>
    <EnumerationType name="FaultKind">
      <Item name="none" value="1" description="no fault"/>
      <Item name="constant" value="2" description="lock-in: f(t) = A (paper case 1)"/>
      <Item name="sine" value="3" description="f(t) = A sin(omega t) (paper case 2)"/>
      <Item name="exponential" value="4" description="f(t) = A exp(-decay t) (paper case 3)"/>
      <Item name="loss" value="5" description="loss of effectiveness: the actuator delivers (1 - A) of its command"/>
      <Item name="free" value="6" description="free-swinging joint: no torque"/>
    </EnumerationType>
    <EnumerationType name="FaultMode">
      <Item name="add" value="1" description="tau = sat(tau_cmd) + f(t) (paper eq. 7)"/>
      <Item name="replace" value="2" description="tau = f(t): a stuck actuator"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: invalid calls, invalid parameters, failed steps (on by default)"/>
    <Category name="logStatusWarning" description="Warnings (on by default)"/>
    <Category name="logFmiCall" description="Every FMI function call with its arguments (debug logging)"/>
    <Category name="logEvents" description="Events of the model: fault onset and end, saturation, limits (debug logging)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="6" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" declaredType="Time" description="Simulation time"/>
    <Float64 name="tau" valueReference="1" description="Commanded joint torque, held over the communication step" causality="input" variability="continuous" declaredType="Torque" start="0"><Dimension start="6"/></Float64>
    <Float64 name="q" valueReference="2" description="Joint angle (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated" declaredType="Angle" reinit="true"><Dimension start="6"/></Float64>
    <Float64 name="qd" valueReference="3" description="Joint velocity (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated" declaredType="AngularVelocity" reinit="true"><Dimension start="6"/></Float64>
    <Float64 name="qdd" valueReference="4" description="Joint acceleration: in co-simulation the mean over the last communication step (0 at the start), in model exchange der(qd) at the current state" causality="output" variability="continuous" initial="calculated" declaredType="AngularAcceleration"><Dimension start="6"/></Float64>
    <Float64 name="tau_applied" valueReference="5" description="Torque acting on the joint at the end of the last step: saturated command plus or replaced by the fault (0 at the start)" causality="output" variability="continuous" initial="calculated" declaredType="Torque"><Dimension start="6"/></Float64>
    <Float64 name="tau_fault" valueReference="6" description="What the fault changes: tau_applied - sat(tau) (0 at the start)" causality="output" variability="continuous" initial="calculated" declaredType="Torque"><Dimension start="6"/></Float64>
    <Float64 name="ee" valueReference="7" description="End-effector (DH frame 6 origin) position in the base frame" causality="output" variability="continuous" initial="calculated" declaredType="Position"><Dimension start="3"/></Float64>
    <Boolean name="fault_active" valueReference="8" description="The fault acts at this time" causality="output" variability="discrete" initial="calculated"/>
    <Boolean name="saturated" valueReference="9" description="The command exceeded tau_max during the last step (Table 1 torque saturation)" causality="output" variability="discrete" initial="calculated"><Dimension start="6"/></Boolean>
    <Boolean name="at_position_limit" valueReference="10" description="The joint rests on its Table 1 position stop" causality="output" variability="discrete" initial="calculated"><Dimension start="6"/></Boolean>
    <Boolean name="over_velocity_limit" valueReference="11" description="|qd| exceeds the Table 1 velocity limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Dimension start="6"/></Boolean>
    <Boolean name="over_acceleration_limit" valueReference="12" description="|qdd| exceeds the Table 1 acceleration limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Dimension start="6"/></Boolean>
    <Float64 name="payload" valueReference="13" description="Point mass at the frame-6 origin (the wrist centre), as rtb's payload(); the paper uses 2.5 to 4 kg" causality="parameter" variability="fixed" declaredType="Mass" min="0" start="2.5"/>
    <Float64 name="q0" valueReference="14" description="Initial joint angle (the paper's start: 1 rad on every joint)" causality="parameter" variability="fixed" declaredType="Angle" start="1"><Dimension start="6"/></Float64>
    <Float64 name="qd0" valueReference="15" description="Initial joint velocity" causality="parameter" variability="fixed" declaredType="AngularVelocity" start="0"><Dimension start="6"/></Float64>
    <Boolean name="friction" valueReference="16" description="Include rtb's viscous and Coulomb joint friction (the paper runs without)" causality="parameter" variability="fixed" start="false"/>
    <Boolean name="stops" valueReference="17" description="Table 1 position limits act as rigid inelastic mechanical stops (impulses at contact, held while pushed, released when the stop would pull)" causality="parameter" variability="fixed" start="true"/>
    <Float64 name="tau_max" valueReference="18" description="Actuator torque limit (Table 1); commands are always saturated to +-tau_max" causality="parameter" variability="fixed" declaredType="Torque" start="206 206 206 73 54 28"><Dimension start="6"/></Float64>
    <Enumeration name="fault.kind" valueReference="19" description="Fault shape" causality="parameter" variability="tunable" declaredType="FaultKind" start="1"/>
    <Int32 name="fault.joint" valueReference="20" description="Faulty joint, 1 to 6" causality="parameter" variability="tunable" min="1" max="6" start="2"/>
    <Float64 name="fault.amplitude" valueReference="21" description="Signed amplitude A (for kind = loss: the lost fraction, 0 to 1, no unit)" causality="parameter" variability="tunable" declaredType="Torque" start="40"/>
    <Float64 name="fault.t_on" valueReference="22" description="Start of the fault window (inclusive)" causality="parameter" variability="fixed" declaredType="Time" start="1.5"/>
    <Float64 name="fault.t_off" valueReference="23" description="End of the fault window (inclusive); must not be before fault.t_on" causality="parameter" variability="tunable" declaredType="Time" start="2.5"/>
    <Float64 name="fault.omega" valueReference="24" description="Angular frequency of kind = sine (absolute time, as in the paper)" causality="parameter" variability="tunable" declaredType="AngularVelocity" start="0.3"/>
    <Float64 name="fault.decay" valueReference="25" description="Decay rate of kind = exponential (absolute time, as in the paper)" causality="parameter" variability="tunable" declaredType="Rate" start="0.5"/>
    <Enumeration name="fault.mode" valueReference="26" description="Add the fault torque to the actuator's or replace it" causality="parameter" variability="tunable" declaredType="FaultMode" start="1"/>
    <Float64 name="step_size" valueReference="27" description="Longest internal RK4 step; a communication step is split into equal substeps no longer than this" causality="parameter" variability="fixed" declaredType="Time" start="0.001"/>
    <String name="telemetry" valueReference="28" description="Address of a puma-logger sidecar (host:port); empty: no telemetry (co-simulation only)" causality="parameter" variability="fixed"><Start value=""/></String>
    <Float64 name="der(q)" valueReference="29" description="der(q): the joint velocity; 0 while the joint rests on its stop (model exchange)" causality="local" variability="continuous" initial="calculated" declaredType="AngularVelocity" derivative="2"><Dimension start="6"/></Float64>
    <Float64 name="der(qd)" valueReference="30" description="der(qd): the joint acceleration from forward dynamics at the current state and command (saturation, fault and stops included)" causality="local" variability="continuous" initial="calculated" declaredType="AngularAcceleration" derivative="3"><Dimension start="6"/></Float64>
    <Float64 name="tau_stop" valueReference="31" description="Torque the mechanical stop supplies to a joint held on it, M qdd + h - tau_applied (0 while the joint is free; 0 at the start)" causality="output" variability="continuous" initial="calculated" declaredType="Torque"><Dimension start="6"/></Float64>
    <Float64 name="event_indicators" valueReference="32" description="Two per joint j, at 2j-1 and 2j: q_max + 1e-10 - q and q + q_max + 1e-10 (rad) while the joint is free (a sign change is a stop contact); while it is held on a stop, that stop's entry is the magnitude of the torque the stop supplies plus 1e-9 (N.m; a sign change is the release)" causality="local" variability="continuous" initial="calculated"><Dimension start="12"/></Float64>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="2" dependencies=""/>
    <Output valueReference="3" dependencies=""/>
    <Output valueReference="4" dependencies=""/>
    <Output valueReference="5" dependencies=""/>
    <Output valueReference="6" dependencies=""/>
    <Output valueReference="7" dependencies=""/>
    <Output valueReference="8" dependencies=""/>
    <Output valueReference="9" dependencies=""/>
    <Output valueReference="10" dependencies=""/>
    <Output valueReference="11" dependencies=""/>
    <Output valueReference="12" dependencies=""/>
    <Output valueReference="31" dependencies=""/>
    <ContinuousStateDerivative valueReference="29" dependencies="3"/>
    <ContinuousStateDerivative valueReference="30" dependencies="1 2 3"/>
    <InitialUnknown valueReference="2" dependencies="14"/>
    <InitialUnknown valueReference="3" dependencies="15"/>
    <InitialUnknown valueReference="4" dependencies=""/>
    <InitialUnknown valueReference="5" dependencies=""/>
    <InitialUnknown valueReference="6" dependencies=""/>
    <InitialUnknown valueReference="7" dependencies="14"/>
    <InitialUnknown valueReference="8" dependencies="19 22 23"/>
    <InitialUnknown valueReference="9" dependencies=""/>
    <InitialUnknown valueReference="10" dependencies="14"/>
    <InitialUnknown valueReference="11" dependencies="15"/>
    <InitialUnknown valueReference="12" dependencies=""/>
    <InitialUnknown valueReference="29"/>
    <InitialUnknown valueReference="30"/>
    <InitialUnknown valueReference="31" dependencies=""/>
    <EventIndicator valueReference="32"/>
  </ModelStructure>
</fmiModelDescription>
