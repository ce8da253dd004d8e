<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PumaPlant" guid="{8c4e2a3e-5d1b-4a6f-9c3e-1b2a7d5e6f06}" description="PUMA 560 arm (rtb/Corke-Armstrong parameters, recursive Newton-Euler) with payload, Table 1 actuator limits and injectable actuator faults" version="0.1.0" generationTool="fmi2-export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="12">
  <ModelExchange modelIdentifier="PumaPlant" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
  <CoSimulation modelIdentifier="PumaPlant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="true"/>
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
  <LogCategories>
    <Category name="logStatusError" description="Errors: invalid calls, invalid parameters, failed steps (on by default)"/>
    <Category name="logStatusWarning" description="Warnings (on by default)"/>
    <Category name="logFmiCall" description="Every FMI function call with its arguments (debug logging)"/>
    <Category name="logEvents" description="Events of the model: fault onset and end, saturation, limits (debug logging)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="6" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="tau[1]" valueReference="1" description="Commanded joint torque, held over the communication step" causality="input" variability="continuous"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="tau[2]" valueReference="2" description="Commanded joint torque, held over the communication step" causality="input" variability="continuous"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="tau[3]" valueReference="3" description="Commanded joint torque, held over the communication step" causality="input" variability="continuous"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="tau[4]" valueReference="4" description="Commanded joint torque, held over the communication step" causality="input" variability="continuous"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="tau[5]" valueReference="5" description="Commanded joint torque, held over the communication step" causality="input" variability="continuous"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="tau[6]" valueReference="6" description="Commanded joint torque, held over the communication step" causality="input" variability="continuous"><Real unit="N.m" start="0"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="q[1]" valueReference="7" description="Joint angle (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad" reinit="true"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="q[2]" valueReference="8" description="Joint angle (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad" reinit="true"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="q[3]" valueReference="9" description="Joint angle (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad" reinit="true"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="q[4]" valueReference="10" description="Joint angle (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad" reinit="true"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="q[5]" valueReference="11" description="Joint angle (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad" reinit="true"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="q[6]" valueReference="12" description="Joint angle (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad" reinit="true"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="qd[1]" valueReference="13" description="Joint velocity (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" reinit="true"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="qd[2]" valueReference="14" description="Joint velocity (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" reinit="true"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="qd[3]" valueReference="15" description="Joint velocity (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" reinit="true"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="qd[4]" valueReference="16" description="Joint velocity (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" reinit="true"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="qd[5]" valueReference="17" description="Joint velocity (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" reinit="true"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="qd[6]" valueReference="18" description="Joint velocity (a continuous state in model exchange)" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s" reinit="true"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="qdd[1]" valueReference="19" description="Joint acceleration: in co-simulation the mean over the last communication step (0 at the start), in model exchange der(qd) at the current state" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="qdd[2]" valueReference="20" description="Joint acceleration: in co-simulation the mean over the last communication step (0 at the start), in model exchange der(qd) at the current state" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="qdd[3]" valueReference="21" description="Joint acceleration: in co-simulation the mean over the last communication step (0 at the start), in model exchange der(qd) at the current state" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="qdd[4]" valueReference="22" description="Joint acceleration: in co-simulation the mean over the last communication step (0 at the start), in model exchange der(qd) at the current state" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="qdd[5]" valueReference="23" description="Joint acceleration: in co-simulation the mean over the last communication step (0 at the start), in model exchange der(qd) at the current state" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="qdd[6]" valueReference="24" description="Joint acceleration: in co-simulation the mean over the last communication step (0 at the start), in model exchange der(qd) at the current state" causality="output" variability="continuous" initial="calculated"><Real unit="rad/s2"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="tau_applied[1]" valueReference="25" description="Torque acting on the joint at the end of the last step: saturated command plus or replaced by the fault (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="tau_applied[2]" valueReference="26" description="Torque acting on the joint at the end of the last step: saturated command plus or replaced by the fault (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="tau_applied[3]" valueReference="27" description="Torque acting on the joint at the end of the last step: saturated command plus or replaced by the fault (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="tau_applied[4]" valueReference="28" description="Torque acting on the joint at the end of the last step: saturated command plus or replaced by the fault (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="tau_applied[5]" valueReference="29" description="Torque acting on the joint at the end of the last step: saturated command plus or replaced by the fault (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="tau_applied[6]" valueReference="30" description="Torque acting on the joint at the end of the last step: saturated command plus or replaced by the fault (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="tau_fault[1]" valueReference="31" description="What the fault changes: tau_applied - sat(tau) (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="tau_fault[2]" valueReference="32" description="What the fault changes: tau_applied - sat(tau) (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="tau_fault[3]" valueReference="33" description="What the fault changes: tau_applied - sat(tau) (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="tau_fault[4]" valueReference="34" description="What the fault changes: tau_applied - sat(tau) (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="tau_fault[5]" valueReference="35" description="What the fault changes: tau_applied - sat(tau) (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="tau_fault[6]" valueReference="36" description="What the fault changes: tau_applied - sat(tau) (0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="ee[1]" valueReference="37" description="End-effector (DH frame 6 origin) position in the base frame" causality="output" variability="continuous" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="ee[2]" valueReference="38" description="End-effector (DH frame 6 origin) position in the base frame" causality="output" variability="continuous" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="ee[3]" valueReference="39" description="End-effector (DH frame 6 origin) position in the base frame" causality="output" variability="continuous" initial="calculated"><Real unit="m"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="fault_active" valueReference="40" description="The fault acts at this time" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="saturated[1]" valueReference="41" description="The command exceeded tau_max during the last step (Table 1 torque saturation)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="saturated[2]" valueReference="42" description="The command exceeded tau_max during the last step (Table 1 torque saturation)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="saturated[3]" valueReference="43" description="The command exceeded tau_max during the last step (Table 1 torque saturation)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="saturated[4]" valueReference="44" description="The command exceeded tau_max during the last step (Table 1 torque saturation)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="saturated[5]" valueReference="45" description="The command exceeded tau_max during the last step (Table 1 torque saturation)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="saturated[6]" valueReference="46" description="The command exceeded tau_max during the last step (Table 1 torque saturation)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="at_position_limit[1]" valueReference="47" description="The joint rests on its Table 1 position stop" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="at_position_limit[2]" valueReference="48" description="The joint rests on its Table 1 position stop" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="at_position_limit[3]" valueReference="49" description="The joint rests on its Table 1 position stop" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="at_position_limit[4]" valueReference="50" description="The joint rests on its Table 1 position stop" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="at_position_limit[5]" valueReference="51" description="The joint rests on its Table 1 position stop" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="at_position_limit[6]" valueReference="52" description="The joint rests on its Table 1 position stop" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="over_velocity_limit[1]" valueReference="53" description="|qd| exceeds the Table 1 velocity limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 54 --><ScalarVariable name="over_velocity_limit[2]" valueReference="54" description="|qd| exceeds the Table 1 velocity limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 55 --><ScalarVariable name="over_velocity_limit[3]" valueReference="55" description="|qd| exceeds the Table 1 velocity limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="over_velocity_limit[4]" valueReference="56" description="|qd| exceeds the Table 1 velocity limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 57 --><ScalarVariable name="over_velocity_limit[5]" valueReference="57" description="|qd| exceeds the Table 1 velocity limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 58 --><ScalarVariable name="over_velocity_limit[6]" valueReference="58" description="|qd| exceeds the Table 1 velocity limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="over_acceleration_limit[1]" valueReference="59" description="|qdd| exceeds the Table 1 acceleration limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 60 --><ScalarVariable name="over_acceleration_limit[2]" valueReference="60" description="|qdd| exceeds the Table 1 acceleration limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 61 --><ScalarVariable name="over_acceleration_limit[3]" valueReference="61" description="|qdd| exceeds the Table 1 acceleration limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 62 --><ScalarVariable name="over_acceleration_limit[4]" valueReference="62" description="|qdd| exceeds the Table 1 acceleration limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 63 --><ScalarVariable name="over_acceleration_limit[5]" valueReference="63" description="|qdd| exceeds the Table 1 acceleration limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 64 --><ScalarVariable name="over_acceleration_limit[6]" valueReference="64" description="|qdd| exceeds the Table 1 acceleration limit (reported, not enforced)" causality="output" variability="discrete" initial="calculated"><Boolean/></ScalarVariable>
    <!-- 65 --><ScalarVariable name="payload" valueReference="65" description="Point mass at the frame-6 origin (the wrist centre), as rtb's payload(); the paper uses 2.5 to 4 kg" causality="parameter" variability="fixed"><Real unit="kg" min="0" start="2.5"/></ScalarVariable>
    <!-- 66 --><ScalarVariable name="q0[1]" valueReference="66" description="Initial joint angle (the paper's start: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 67 --><ScalarVariable name="q0[2]" valueReference="67" description="Initial joint angle (the paper's start: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 68 --><ScalarVariable name="q0[3]" valueReference="68" description="Initial joint angle (the paper's start: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 69 --><ScalarVariable name="q0[4]" valueReference="69" description="Initial joint angle (the paper's start: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 70 --><ScalarVariable name="q0[5]" valueReference="70" description="Initial joint angle (the paper's start: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 71 --><ScalarVariable name="q0[6]" valueReference="71" description="Initial joint angle (the paper's start: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 72 --><ScalarVariable name="qd0[1]" valueReference="72" description="Initial joint velocity" causality="parameter" variability="fixed"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 73 --><ScalarVariable name="qd0[2]" valueReference="73" description="Initial joint velocity" causality="parameter" variability="fixed"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 74 --><ScalarVariable name="qd0[3]" valueReference="74" description="Initial joint velocity" causality="parameter" variability="fixed"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 75 --><ScalarVariable name="qd0[4]" valueReference="75" description="Initial joint velocity" causality="parameter" variability="fixed"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 76 --><ScalarVariable name="qd0[5]" valueReference="76" description="Initial joint velocity" causality="parameter" variability="fixed"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 77 --><ScalarVariable name="qd0[6]" valueReference="77" description="Initial joint velocity" causality="parameter" variability="fixed"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 78 --><ScalarVariable name="friction" valueReference="78" description="Include rtb's viscous and Coulomb joint friction (the paper runs without)" causality="parameter" variability="fixed"><Boolean start="false"/></ScalarVariable>
    <!-- 79 --><ScalarVariable name="stops" valueReference="79" description="Table 1 position limits act as rigid inelastic mechanical stops (impulses at contact, held while pushed, released when the stop would pull)" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
    <!-- 80 --><ScalarVariable name="tau_max[1]" valueReference="80" description="Actuator torque limit (Table 1); commands are always saturated to +-tau_max" causality="parameter" variability="fixed"><Real unit="N.m" start="206"/></ScalarVariable>
    <!-- 81 --><ScalarVariable name="tau_max[2]" valueReference="81" description="Actuator torque limit (Table 1); commands are always saturated to +-tau_max" causality="parameter" variability="fixed"><Real unit="N.m" start="206"/></ScalarVariable>
    <!-- 82 --><ScalarVariable name="tau_max[3]" valueReference="82" description="Actuator torque limit (Table 1); commands are always saturated to +-tau_max" causality="parameter" variability="fixed"><Real unit="N.m" start="206"/></ScalarVariable>
    <!-- 83 --><ScalarVariable name="tau_max[4]" valueReference="83" description="Actuator torque limit (Table 1); commands are always saturated to +-tau_max" causality="parameter" variability="fixed"><Real unit="N.m" start="73"/></ScalarVariable>
    <!-- 84 --><ScalarVariable name="tau_max[5]" valueReference="84" description="Actuator torque limit (Table 1); commands are always saturated to +-tau_max" causality="parameter" variability="fixed"><Real unit="N.m" start="54"/></ScalarVariable>
    <!-- 85 --><ScalarVariable name="tau_max[6]" valueReference="85" description="Actuator torque limit (Table 1); commands are always saturated to +-tau_max" causality="parameter" variability="fixed"><Real unit="N.m" start="28"/></ScalarVariable>
    <!-- 86 --><ScalarVariable name="fault.kind" valueReference="86" description="Fault shape (1 = none, 2 = constant, 3 = sine, 4 = exponential, 5 = loss, 6 = free)" causality="parameter" variability="tunable"><Integer min="1" max="6" start="1"/></ScalarVariable>
    <!-- 87 --><ScalarVariable name="fault.joint" valueReference="87" description="Faulty joint, 1 to 6" causality="parameter" variability="tunable"><Integer min="1" max="6" start="2"/></ScalarVariable>
    <!-- 88 --><ScalarVariable name="fault.amplitude" valueReference="88" description="Signed amplitude A (for kind = loss: the lost fraction, 0 to 1, no unit)" causality="parameter" variability="tunable"><Real unit="N.m" start="40"/></ScalarVariable>
    <!-- 89 --><ScalarVariable name="fault.t_on" valueReference="89" description="Start of the fault window (inclusive)" causality="parameter" variability="fixed"><Real unit="s" start="1.5"/></ScalarVariable>
    <!-- 90 --><ScalarVariable name="fault.t_off" valueReference="90" description="End of the fault window (inclusive); must not be before fault.t_on" causality="parameter" variability="tunable"><Real unit="s" start="2.5"/></ScalarVariable>
    <!-- 91 --><ScalarVariable name="fault.omega" valueReference="91" description="Angular frequency of kind = sine (absolute time, as in the paper)" causality="parameter" variability="tunable"><Real unit="rad/s" start="0.3"/></ScalarVariable>
    <!-- 92 --><ScalarVariable name="fault.decay" valueReference="92" description="Decay rate of kind = exponential (absolute time, as in the paper)" causality="parameter" variability="tunable"><Real unit="1/s" start="0.5"/></ScalarVariable>
    <!-- 93 --><ScalarVariable name="fault.mode" valueReference="93" description="Add the fault torque to the actuator's or replace it (1 = add, 2 = replace)" causality="parameter" variability="tunable"><Integer min="1" max="2" start="1"/></ScalarVariable>
    <!-- 94 --><ScalarVariable name="step_size" valueReference="94" description="Longest internal RK4 step; a communication step is split into equal substeps no longer than this" causality="parameter" variability="fixed"><Real unit="s" start="0.001"/></ScalarVariable>
    <!-- 95 --><ScalarVariable name="telemetry" valueReference="95" description="Address of a puma-logger sidecar (host:port); empty: no telemetry (co-simulation only)" causality="parameter" variability="fixed"><String start=""/></ScalarVariable>
    <!-- 96 --><ScalarVariable name="der(q[1])" valueReference="96" description="der(q): the joint velocity; 0 while the joint rests on its stop (model exchange)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="7"/></ScalarVariable>
    <!-- 97 --><ScalarVariable name="der(q[2])" valueReference="97" description="der(q): the joint velocity; 0 while the joint rests on its stop (model exchange)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="8"/></ScalarVariable>
    <!-- 98 --><ScalarVariable name="der(q[3])" valueReference="98" description="der(q): the joint velocity; 0 while the joint rests on its stop (model exchange)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="9"/></ScalarVariable>
    <!-- 99 --><ScalarVariable name="der(q[4])" valueReference="99" description="der(q): the joint velocity; 0 while the joint rests on its stop (model exchange)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="10"/></ScalarVariable>
    <!-- 100 --><ScalarVariable name="der(q[5])" valueReference="100" description="der(q): the joint velocity; 0 while the joint rests on its stop (model exchange)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="11"/></ScalarVariable>
    <!-- 101 --><ScalarVariable name="der(q[6])" valueReference="101" description="der(q): the joint velocity; 0 while the joint rests on its stop (model exchange)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s" derivative="12"/></ScalarVariable>
    <!-- 102 --><ScalarVariable name="der(qd[1])" valueReference="102" description="der(qd): the joint acceleration from forward dynamics at the current state and command (saturation, fault and stops included)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s2" derivative="13"/></ScalarVariable>
    <!-- 103 --><ScalarVariable name="der(qd[2])" valueReference="103" description="der(qd): the joint acceleration from forward dynamics at the current state and command (saturation, fault and stops included)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s2" derivative="14"/></ScalarVariable>
    <!-- 104 --><ScalarVariable name="der(qd[3])" valueReference="104" description="der(qd): the joint acceleration from forward dynamics at the current state and command (saturation, fault and stops included)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s2" derivative="15"/></ScalarVariable>
    <!-- 105 --><ScalarVariable name="der(qd[4])" valueReference="105" description="der(qd): the joint acceleration from forward dynamics at the current state and command (saturation, fault and stops included)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s2" derivative="16"/></ScalarVariable>
    <!-- 106 --><ScalarVariable name="der(qd[5])" valueReference="106" description="der(qd): the joint acceleration from forward dynamics at the current state and command (saturation, fault and stops included)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s2" derivative="17"/></ScalarVariable>
    <!-- 107 --><ScalarVariable name="der(qd[6])" valueReference="107" description="der(qd): the joint acceleration from forward dynamics at the current state and command (saturation, fault and stops included)" causality="local" variability="continuous" initial="calculated"><Real unit="rad/s2" derivative="18"/></ScalarVariable>
    <!-- 108 --><ScalarVariable name="tau_stop[1]" valueReference="108" description="Torque the mechanical stop supplies to a joint held on it, M qdd + h - tau_applied (0 while the joint is free; 0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 109 --><ScalarVariable name="tau_stop[2]" valueReference="109" description="Torque the mechanical stop supplies to a joint held on it, M qdd + h - tau_applied (0 while the joint is free; 0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 110 --><ScalarVariable name="tau_stop[3]" valueReference="110" description="Torque the mechanical stop supplies to a joint held on it, M qdd + h - tau_applied (0 while the joint is free; 0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 111 --><ScalarVariable name="tau_stop[4]" valueReference="111" description="Torque the mechanical stop supplies to a joint held on it, M qdd + h - tau_applied (0 while the joint is free; 0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 112 --><ScalarVariable name="tau_stop[5]" valueReference="112" description="Torque the mechanical stop supplies to a joint held on it, M qdd + h - tau_applied (0 while the joint is free; 0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 113 --><ScalarVariable name="tau_stop[6]" valueReference="113" description="Torque the mechanical stop supplies to a joint held on it, M qdd + h - tau_applied (0 while the joint is free; 0 at the start)" causality="output" variability="continuous" initial="calculated"><Real unit="N.m"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies=""/>
      <Unknown index="10" dependencies=""/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
      <Unknown index="13" dependencies=""/>
      <Unknown index="14" dependencies=""/>
      <Unknown index="15" dependencies=""/>
      <Unknown index="16" dependencies=""/>
      <Unknown index="17" dependencies=""/>
      <Unknown index="18" dependencies=""/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies=""/>
      <Unknown index="38" dependencies=""/>
      <Unknown index="39" dependencies=""/>
      <Unknown index="40" dependencies=""/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies=""/>
      <Unknown index="48" dependencies=""/>
      <Unknown index="49" dependencies=""/>
      <Unknown index="50" dependencies=""/>
      <Unknown index="51" dependencies=""/>
      <Unknown index="52" dependencies=""/>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="108" dependencies=""/>
      <Unknown index="109" dependencies=""/>
      <Unknown index="110" dependencies=""/>
      <Unknown index="111" dependencies=""/>
      <Unknown index="112" dependencies=""/>
      <Unknown index="113" dependencies=""/>
    </Outputs>
    <Derivatives>
      <Unknown index="96" dependencies="13"/>
      <Unknown index="97" dependencies="14"/>
      <Unknown index="98" dependencies="15"/>
      <Unknown index="99" dependencies="16"/>
      <Unknown index="100" dependencies="17"/>
      <Unknown index="101" dependencies="18"/>
      <Unknown index="102" dependencies="1 2 3 4 5 6 8 9 10 11 13 14 15 16 17 18"/>
      <Unknown index="103" dependencies="1 2 3 4 5 6 8 9 10 11 13 14 15 16 17 18"/>
      <Unknown index="104" dependencies="1 2 3 4 5 6 8 9 10 11 13 14 15 16 17 18"/>
      <Unknown index="105" dependencies="1 2 3 4 5 6 8 9 10 11 13 14 15 16 17 18"/>
      <Unknown index="106" dependencies="1 2 3 4 5 6 8 9 10 11 13 14 15 16 17 18"/>
      <Unknown index="107" dependencies="1 2 3 4 5 6 8 9 10 11 13 14 15 16 17 18"/>
    </Derivatives>
    <InitialUnknowns>
      <Unknown index="7" dependencies="66"/>
      <Unknown index="8" dependencies="67"/>
      <Unknown index="9" dependencies="68"/>
      <Unknown index="10" dependencies="69"/>
      <Unknown index="11" dependencies="70"/>
      <Unknown index="12" dependencies="71"/>
      <Unknown index="13" dependencies="72"/>
      <Unknown index="14" dependencies="73"/>
      <Unknown index="15" dependencies="74"/>
      <Unknown index="16" dependencies="75"/>
      <Unknown index="17" dependencies="76"/>
      <Unknown index="18" dependencies="77"/>
      <Unknown index="19" dependencies=""/>
      <Unknown index="20" dependencies=""/>
      <Unknown index="21" dependencies=""/>
      <Unknown index="22" dependencies=""/>
      <Unknown index="23" dependencies=""/>
      <Unknown index="24" dependencies=""/>
      <Unknown index="25" dependencies=""/>
      <Unknown index="26" dependencies=""/>
      <Unknown index="27" dependencies=""/>
      <Unknown index="28" dependencies=""/>
      <Unknown index="29" dependencies=""/>
      <Unknown index="30" dependencies=""/>
      <Unknown index="31" dependencies=""/>
      <Unknown index="32" dependencies=""/>
      <Unknown index="33" dependencies=""/>
      <Unknown index="34" dependencies=""/>
      <Unknown index="35" dependencies=""/>
      <Unknown index="36" dependencies=""/>
      <Unknown index="37" dependencies="66 67 68"/>
      <Unknown index="38" dependencies="66 67 68"/>
      <Unknown index="39" dependencies="67 68"/>
      <Unknown index="40" dependencies="86 89 90"/>
      <Unknown index="41" dependencies=""/>
      <Unknown index="42" dependencies=""/>
      <Unknown index="43" dependencies=""/>
      <Unknown index="44" dependencies=""/>
      <Unknown index="45" dependencies=""/>
      <Unknown index="46" dependencies=""/>
      <Unknown index="47" dependencies="66"/>
      <Unknown index="48" dependencies="67"/>
      <Unknown index="49" dependencies="68"/>
      <Unknown index="50" dependencies="69"/>
      <Unknown index="51" dependencies="70"/>
      <Unknown index="52" dependencies="71"/>
      <Unknown index="53" dependencies="72"/>
      <Unknown index="54" dependencies="73"/>
      <Unknown index="55" dependencies="74"/>
      <Unknown index="56" dependencies="75"/>
      <Unknown index="57" dependencies="76"/>
      <Unknown index="58" dependencies="77"/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="96"/>
      <Unknown index="97"/>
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
      <Unknown index="108" dependencies=""/>
      <Unknown index="109" dependencies=""/>
      <Unknown index="110" dependencies=""/>
      <Unknown index="111" dependencies=""/>
      <Unknown index="112" dependencies=""/>
      <Unknown index="113" dependencies=""/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
