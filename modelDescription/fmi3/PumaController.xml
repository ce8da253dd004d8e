<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="PumaController" instantiationToken="{3f9b7c2d-8e4a-4b1c-a5d6-2e7f9c1b3a07}" description="Trajectory (5th/7th-degree polynomial), PID, pole placement with integral term and the hybrid of both for the PUMA 560; reports open-, closed-loop and frozen-time poles" version="0.1.0" generationTool="fmi3-export 0.1.0" variableNamingConvention="structured">
  <ModelExchange modelIdentifier="PumaController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="true" needsCompletedIntegratorStep="false" providesEvaluateDiscreteStates="false"/>
  <CoSimulation modelIdentifier="PumaController" needsExecutionTool="false" canBeInstantiatedOnlyOncePerProcess="false" canGetAndSetFMUState="true" canSerializeFMUState="true" providesDirectionalDerivatives="false" providesAdjointDerivatives="false" providesPerElementDependencies="true" canHandleVariableCommunicationStepSize="true" maxOutputDerivativeOrder="0" providesIntermediateUpdate="false" mightReturnEarlyFromDoStep="true" canReturnEarlyAfterIntermediateUpdate="false" hasEventMode="true" providesEvaluateDiscreteStates="false"/>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit s="-1" rad="1"/></Unit>
    <Unit name="rad/s2"><BaseUnit s="-2" rad="1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.m/rad"><BaseUnit kg="1" m="2" s="-2" rad="-1"/></Unit>
    <Unit name="N.m/(rad.s)"><BaseUnit kg="1" m="2" s="-3" rad="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <Float64Type name="Angle" unit="rad"/>
    <Float64Type name="AngularVelocity" unit="rad/s"/>
    <Float64Type name="AngularAcceleration" unit="rad/s2"/>
    <Float64Type name="Torque" unit="N.m"/>
    <Float64Type name="TorsionalStiffness" unit="N.m/rad"/>
    <Float64Type name="IntegralGain" unit="N.m/(rad.s)"/>
    <Float64Type name="TorsionalDamping" unit="N.m.s/rad"/>
    <Float64Type name="Mass" unit="kg"/>
    <Float64Type name="Time" unit="s"/>
    <Float64Type name="Rate" unit="1/s"/>
    <EnumerationType name="ControlMode">
      <Item name="pid" value="1" description="independent-joint PID (paper eq. 9)"/>
      <Item name="pole_placement" value="2" description="state feedback -Kg x from pole placement, plus the integral term Kgi (paper eq. 10, section 5.3)"/>
      <Item name="hybrid" value="3" description="PID plus the state feedback (the paper's hybrid)"/>
    </EnumerationType>
    <EnumerationType name="GainPreset">
      <Item name="paper" value="1" description="the paper's printed gains, exactly as printed (they do not stabilise the arm)"/>
      <Item name="tuned" value="2" description="gains that converge in all three paper fault cases with the 2.5 kg payload"/>
      <Item name="custom" value="3" description="the Kp, Ki, Kd, Kgi, derivative, compensation, anti_windup and design.pole_* parameters"/>
    </EnumerationType>
    <EnumerationType name="DerivativeAction">
      <Item name="error" value="1" description="Kd (qd_des - qd) (paper eq. 9)"/>
      <Item name="measurement" value="2" description="Kd (-qd): no derivative kick from the reference"/>
    </EnumerationType>
    <EnumerationType name="Compensation">
      <Item name="none" value="1" description="feedback only (the paper)"/>
      <Item name="gravity" value="2" description="+ g(q) at the measured q"/>
      <Item name="feedforward" value="3" description="+ inverse dynamics tau(q_des, qd_des, qdd_des)"/>
    </EnumerationType>
    <EnumerationType name="LinearModel">
      <Item name="rne" value="1" description="exact linearization of the RNEA model with design.payload"/>
      <Item name="appendix1" value="2" description="the paper's Appendix 1 closed-form M0, C0, K0 at the design point"/>
      <Item name="appendix2" value="3" description="the paper's printed Appendix 2 matrices (the design point is ignored)"/>
    </EnumerationType>
  </TypeDefinitions>
  <LogCategories>
    <Category name="logStatusError" description="Errors: invalid calls, invalid parameters, failed steps (on by default)"/>
    <Category name="logStatusWarning" description="Warnings (on by default)"/>
    <Category name="logFmiCall" description="Every FMI function call with its arguments (debug logging)"/>
    <Category name="logEvents" description="Events of the model: fault onset and end, saturation, limits (debug logging)"/>
    <Category name="logDesign" description="The state feedback designed at initialisation: the poles, κ(X) of the closed-loop eigenvectors and Kg (debug logging)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="6" stepSize="0.001"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous" declaredType="Time" description="Simulation time"/>
    <Float64 name="q" valueReference="1" description="Measured joint angle, sampled at the start of each communication step" causality="input" variability="continuous" declaredType="Angle" start="1"><Dimension start="6"/></Float64>
    <Float64 name="qd" valueReference="2" description="Measured joint velocity, sampled at the start of each communication step" causality="input" variability="continuous" declaredType="AngularVelocity" start="0"><Dimension start="6"/></Float64>
    <Float64 name="tau" valueReference="3" description="Commanded torque: the law evaluated on the inputs sampled at the start of the last step (a one-step computational delay; no direct feedthrough)" causality="output" variability="discrete" initial="calculated" declaredType="Torque"><Dimension start="6"/></Float64>
    <Float64 name="q_des" valueReference="4" description="Desired joint angle at the current time" causality="output" variability="discrete" initial="calculated" declaredType="Angle"><Dimension start="6"/></Float64>
    <Float64 name="qd_des" valueReference="5" description="Desired joint velocity at the current time" causality="output" variability="discrete" initial="calculated" declaredType="AngularVelocity"><Dimension start="6"/></Float64>
    <Float64 name="e" valueReference="6" description="Residual e = q_des - q the law used at its last sample" causality="output" variability="discrete" initial="calculated" declaredType="Angle"><Dimension start="6"/></Float64>
    <Float64 name="pole_open_re" valueReference="7" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated" declaredType="Rate"><Dimension start="12"/></Float64>
    <Float64 name="pole_open_im" valueReference="8" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated" declaredType="Rate"><Dimension start="12"/></Float64>
    <Float64 name="pole_closed_re" valueReference="9" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated" declaredType="Rate"><Dimension start="12"/></Float64>
    <Float64 name="pole_closed_im" valueReference="10" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated" declaredType="Rate"><Dimension start="12"/></Float64>
    <Float64 name="pole_frozen_re" valueReference="11" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated" declaredType="Rate"><Dimension start="12"/></Float64>
    <Float64 name="pole_frozen_im" valueReference="12" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated" declaredType="Rate"><Dimension start="12"/></Float64>
    <Enumeration name="mode" valueReference="13" description="Control law" causality="parameter" variability="fixed" declaredType="ControlMode" start="1"/>
    <Enumeration name="preset" valueReference="14" description="Gain preset; paper and tuned set gains, poles, derivative, compensation and anti-windup, custom reads the parameters below" causality="parameter" variability="fixed" declaredType="GainPreset" start="2"/>
    <Float64 name="Kp" valueReference="15" description="PID proportional gain (preset = custom)" causality="parameter" variability="fixed" declaredType="TorsionalStiffness" start="450 1200 200 120 120 120"><Dimension start="6"/></Float64>
    <Float64 name="Ki" valueReference="16" description="PID integral gain (preset = custom)" causality="parameter" variability="fixed" declaredType="IntegralGain" start="300 1200 500 500 500 500"><Dimension start="6"/></Float64>
    <Float64 name="Kd" valueReference="17" description="PID derivative gain (preset = custom)" causality="parameter" variability="fixed" declaredType="TorsionalDamping" start="20 200 20 50 50 50"><Dimension start="6"/></Float64>
    <Float64 name="Kgi" valueReference="18" description="Integral gain of pole placement, diagonal (preset = custom)" causality="parameter" variability="fixed" declaredType="IntegralGain" start="600 800 300 60 60 60"><Dimension start="6"/></Float64>
    <Enumeration name="derivative" valueReference="19" description="Derivative action (preset = custom)" causality="parameter" variability="fixed" declaredType="DerivativeAction" start="1"/>
    <Enumeration name="compensation" valueReference="20" description="Model-based torque added to the feedback (preset = custom)" causality="parameter" variability="fixed" declaredType="Compensation" start="2"/>
    <Boolean name="anti_windup" valueReference="21" description="Conditional integration while |tau| &gt; tau_max in the direction of e (preset = custom)" causality="parameter" variability="fixed" start="true"/>
    <Float64 name="tau_max" valueReference="22" description="Actuator limits used by the anti-windup (Table 1)" causality="parameter" variability="fixed" declaredType="Torque" start="206 206 206 73 54 28"><Dimension start="6"/></Float64>
    <Float64 name="payload" valueReference="23" description="Payload of the controller's own model (compensation and frozen-time poles)" causality="parameter" variability="fixed" declaredType="Mass" min="0" start="2.5"/>
    <Float64 name="sample_period" valueReference="24" description="Controller sample period: in co-simulation the law runs at the first communication point of each period (every step when steps are at least this long; 0 = every step), in model exchange at time events every period (&gt; 0); 0.056 = the paper's time step" causality="parameter" variability="fixed" declaredType="Time" min="0" start="0.001"/>
    <Float64 name="frozen_period" valueReference="25" description="Refresh period of the frozen-time poles; 0 = only at the start" causality="parameter" variability="fixed" declaredType="Time" min="0" start="0.1"/>
    <Float64 name="traj.q_start" valueReference="26" description="Trajectory start (the paper: 1 rad on every joint)" causality="parameter" variability="fixed" declaredType="Angle" start="1"><Dimension start="6"/></Float64>
    <Float64 name="traj.q_goal" valueReference="27" description="Trajectory goal (the paper: 1.5, 3, 4, 1.5, 1.5, 1.5 rad)" causality="parameter" variability="fixed" declaredType="Angle" start="1.5 3 4 1.5 1.5 1.5"><Dimension start="6"/></Float64>
    <Float64 name="traj.t_start" valueReference="28" description="Time the motion starts" causality="parameter" variability="fixed" declaredType="Time" start="0"/>
    <Float64 name="traj.duration" valueReference="29" description="Duration of the motion (&gt; 0)" causality="parameter" variability="fixed" declaredType="Time" start="5"/>
    <Int32 name="traj.order" valueReference="30" description="Polynomial degree, 5 or 7 (the paper: 7)" causality="parameter" variability="fixed" min="5" max="7" start="7"/>
    <Float64 name="design.q" valueReference="31" description="Linearization point q* (paper section 5.3)" causality="parameter" variability="fixed" declaredType="Angle" start="1.5 0.0584 -2.142 1.5 1.5 1.5"><Dimension start="6"/></Float64>
    <Float64 name="design.qd" valueReference="32" description="Linearization point qd*" causality="parameter" variability="fixed" declaredType="AngularVelocity" start="2.6 2.6 2.6 2.6 4.3 5.5"><Dimension start="6"/></Float64>
    <Float64 name="design.qdd" valueReference="33" description="Linearization point qdd*" causality="parameter" variability="fixed" declaredType="AngularAcceleration" start="10.4 10.4 10.4 10.4 17.3 22.3"><Dimension start="6"/></Float64>
    <Float64 name="design.payload" valueReference="34" description="Payload of the design model" causality="parameter" variability="fixed" declaredType="Mass" min="0" start="2.5"/>
    <Enumeration name="design.model" valueReference="35" description="Linear model the poles are placed on (preset = custom)" causality="parameter" variability="fixed" declaredType="LinearModel" start="1"/>
    <Float64 name="design.pole_re" valueReference="36" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed" declaredType="Rate" start="-12 -12 -12 -12 -14 -14 -14 -14 -16 -16 -16 -16"><Dimension start="12"/></Float64>
    <Float64 name="design.pole_im" valueReference="37" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed" declaredType="Rate" start="-4 4 -4 4 -6 6 -6 6 -8 8 -8 8"><Dimension start="12"/></Float64>
    <String name="telemetry" valueReference="38" description="Address of a puma-logger sidecar (host:port); empty: no telemetry" causality="parameter" variability="fixed"><Start value=""/></String>
  </ModelVariables>
  <ModelStructure>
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
    <InitialUnknown valueReference="3" dependencies="1 2 13 14 15 17 19 20 23 24 26 27 28 29 30 31 32 33 34 35 36 37"/>
    <InitialUnknown valueReference="4" dependencies="26 27 28 29 30"/>
    <InitialUnknown valueReference="5" dependencies="26 27 28 29 30"/>
    <InitialUnknown valueReference="6" dependencies="1 26 27 28 29 30"/>
    <InitialUnknown valueReference="7" dependencies="14 31 32 33 34 35"/>
    <InitialUnknown valueReference="8" dependencies="14 31 32 33 34 35"/>
    <InitialUnknown valueReference="9" dependencies="13 14 15 17 31 32 33 34 35 36 37"/>
    <InitialUnknown valueReference="10" dependencies="13 14 15 17 31 32 33 34 35 36 37"/>
    <InitialUnknown valueReference="11" dependencies="1 2 13 14 15 17 23 26 27 28 29 30 31 32 33 34 35 36 37"/>
    <InitialUnknown valueReference="12" dependencies="1 2 13 14 15 17 23 26 27 28 29 30 31 32 33 34 35 36 37"/>
  </ModelStructure>
</fmiModelDescription>
