<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="PumaController" guid="{3f9b7c2d-8e4a-4b1c-a5d6-2e7f9c1b3a07}" description="Trajectory (5th/7th-degree polynomial), PID, pole placement with integral term and the hybrid of both for the PUMA 560; reports open-, closed-loop and frozen-time poles" version="0.1.0" generationTool="fmi2-export 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <ModelExchange modelIdentifier="PumaController" needsExecutionTool="false" completedIntegratorStepNotNeeded="true" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <CoSimulation modelIdentifier="PumaController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
  <LogCategories>
    <Category name="logStatusError" description="Errors: invalid calls, invalid parameters, failed steps (on by default)"/>
    <Category name="logStatusWarning" description="Warnings (on by default)"/>
    <Category name="logFmiCall" description="Every FMI function call with its arguments (debug logging)"/>
    <Category name="logEvents" description="Events of the model: fault onset and end, saturation, limits (debug logging)"/>
    <Category name="logDesign" description="The state feedback designed at initialisation: the poles, κ(X) of the closed-loop eigenvectors and Kg (debug logging)"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="6" stepSize="0.001"/>
  <ModelVariables>
    <!-- 1 --><ScalarVariable name="q[1]" valueReference="1" description="Measured joint angle, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 2 --><ScalarVariable name="q[2]" valueReference="2" description="Measured joint angle, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 3 --><ScalarVariable name="q[3]" valueReference="3" description="Measured joint angle, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 4 --><ScalarVariable name="q[4]" valueReference="4" description="Measured joint angle, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 5 --><ScalarVariable name="q[5]" valueReference="5" description="Measured joint angle, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 6 --><ScalarVariable name="q[6]" valueReference="6" description="Measured joint angle, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 7 --><ScalarVariable name="qd[1]" valueReference="7" description="Measured joint velocity, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 8 --><ScalarVariable name="qd[2]" valueReference="8" description="Measured joint velocity, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 9 --><ScalarVariable name="qd[3]" valueReference="9" description="Measured joint velocity, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 10 --><ScalarVariable name="qd[4]" valueReference="10" description="Measured joint velocity, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 11 --><ScalarVariable name="qd[5]" valueReference="11" description="Measured joint velocity, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 12 --><ScalarVariable name="qd[6]" valueReference="12" description="Measured joint velocity, sampled at the start of each communication step" causality="input" variability="continuous"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- 13 --><ScalarVariable name="tau[1]" valueReference="13" description="Commanded torque: the law evaluated on the inputs sampled at the start of the last step (a one-step computational delay; no direct feedthrough)" causality="output" variability="discrete" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 14 --><ScalarVariable name="tau[2]" valueReference="14" description="Commanded torque: the law evaluated on the inputs sampled at the start of the last step (a one-step computational delay; no direct feedthrough)" causality="output" variability="discrete" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 15 --><ScalarVariable name="tau[3]" valueReference="15" description="Commanded torque: the law evaluated on the inputs sampled at the start of the last step (a one-step computational delay; no direct feedthrough)" causality="output" variability="discrete" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 16 --><ScalarVariable name="tau[4]" valueReference="16" description="Commanded torque: the law evaluated on the inputs sampled at the start of the last step (a one-step computational delay; no direct feedthrough)" causality="output" variability="discrete" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 17 --><ScalarVariable name="tau[5]" valueReference="17" description="Commanded torque: the law evaluated on the inputs sampled at the start of the last step (a one-step computational delay; no direct feedthrough)" causality="output" variability="discrete" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 18 --><ScalarVariable name="tau[6]" valueReference="18" description="Commanded torque: the law evaluated on the inputs sampled at the start of the last step (a one-step computational delay; no direct feedthrough)" causality="output" variability="discrete" initial="calculated"><Real unit="N.m"/></ScalarVariable>
    <!-- 19 --><ScalarVariable name="q_des[1]" valueReference="19" description="Desired joint angle at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 20 --><ScalarVariable name="q_des[2]" valueReference="20" description="Desired joint angle at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 21 --><ScalarVariable name="q_des[3]" valueReference="21" description="Desired joint angle at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 22 --><ScalarVariable name="q_des[4]" valueReference="22" description="Desired joint angle at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 23 --><ScalarVariable name="q_des[5]" valueReference="23" description="Desired joint angle at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 24 --><ScalarVariable name="q_des[6]" valueReference="24" description="Desired joint angle at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 25 --><ScalarVariable name="qd_des[1]" valueReference="25" description="Desired joint velocity at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad/s"/></ScalarVariable>
    <!-- 26 --><ScalarVariable name="qd_des[2]" valueReference="26" description="Desired joint velocity at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad/s"/></ScalarVariable>
    <!-- 27 --><ScalarVariable name="qd_des[3]" valueReference="27" description="Desired joint velocity at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad/s"/></ScalarVariable>
    <!-- 28 --><ScalarVariable name="qd_des[4]" valueReference="28" description="Desired joint velocity at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad/s"/></ScalarVariable>
    <!-- 29 --><ScalarVariable name="qd_des[5]" valueReference="29" description="Desired joint velocity at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad/s"/></ScalarVariable>
    <!-- 30 --><ScalarVariable name="qd_des[6]" valueReference="30" description="Desired joint velocity at the current time" causality="output" variability="discrete" initial="calculated"><Real unit="rad/s"/></ScalarVariable>
    <!-- 31 --><ScalarVariable name="e[1]" valueReference="31" description="Residual e = q_des - q the law used at its last sample" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 32 --><ScalarVariable name="e[2]" valueReference="32" description="Residual e = q_des - q the law used at its last sample" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 33 --><ScalarVariable name="e[3]" valueReference="33" description="Residual e = q_des - q the law used at its last sample" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 34 --><ScalarVariable name="e[4]" valueReference="34" description="Residual e = q_des - q the law used at its last sample" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 35 --><ScalarVariable name="e[5]" valueReference="35" description="Residual e = q_des - q the law used at its last sample" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 36 --><ScalarVariable name="e[6]" valueReference="36" description="Residual e = q_des - q the law used at its last sample" causality="output" variability="discrete" initial="calculated"><Real unit="rad"/></ScalarVariable>
    <!-- 37 --><ScalarVariable name="pole_open_re[1]" valueReference="37" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 38 --><ScalarVariable name="pole_open_re[2]" valueReference="38" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 39 --><ScalarVariable name="pole_open_re[3]" valueReference="39" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 40 --><ScalarVariable name="pole_open_re[4]" valueReference="40" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 41 --><ScalarVariable name="pole_open_re[5]" valueReference="41" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 42 --><ScalarVariable name="pole_open_re[6]" valueReference="42" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 43 --><ScalarVariable name="pole_open_re[7]" valueReference="43" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 44 --><ScalarVariable name="pole_open_re[8]" valueReference="44" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 45 --><ScalarVariable name="pole_open_re[9]" valueReference="45" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 46 --><ScalarVariable name="pole_open_re[10]" valueReference="46" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 47 --><ScalarVariable name="pole_open_re[11]" valueReference="47" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 48 --><ScalarVariable name="pole_open_re[12]" valueReference="48" description="Real parts of the eigenvalues of A at the design point (sorted by real, then imaginary part)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 49 --><ScalarVariable name="pole_open_im[1]" valueReference="49" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 50 --><ScalarVariable name="pole_open_im[2]" valueReference="50" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 51 --><ScalarVariable name="pole_open_im[3]" valueReference="51" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 52 --><ScalarVariable name="pole_open_im[4]" valueReference="52" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 53 --><ScalarVariable name="pole_open_im[5]" valueReference="53" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 54 --><ScalarVariable name="pole_open_im[6]" valueReference="54" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 55 --><ScalarVariable name="pole_open_im[7]" valueReference="55" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 56 --><ScalarVariable name="pole_open_im[8]" valueReference="56" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 57 --><ScalarVariable name="pole_open_im[9]" valueReference="57" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 58 --><ScalarVariable name="pole_open_im[10]" valueReference="58" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 59 --><ScalarVariable name="pole_open_im[11]" valueReference="59" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 60 --><ScalarVariable name="pole_open_im[12]" valueReference="60" description="Imaginary parts of the eigenvalues of A at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 61 --><ScalarVariable name="pole_closed_re[1]" valueReference="61" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 62 --><ScalarVariable name="pole_closed_re[2]" valueReference="62" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 63 --><ScalarVariable name="pole_closed_re[3]" valueReference="63" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 64 --><ScalarVariable name="pole_closed_re[4]" valueReference="64" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 65 --><ScalarVariable name="pole_closed_re[5]" valueReference="65" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 66 --><ScalarVariable name="pole_closed_re[6]" valueReference="66" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 67 --><ScalarVariable name="pole_closed_re[7]" valueReference="67" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 68 --><ScalarVariable name="pole_closed_re[8]" valueReference="68" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 69 --><ScalarVariable name="pole_closed_re[9]" valueReference="69" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 70 --><ScalarVariable name="pole_closed_re[10]" valueReference="70" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 71 --><ScalarVariable name="pole_closed_re[11]" valueReference="71" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 72 --><ScalarVariable name="pole_closed_re[12]" valueReference="72" description="Real parts of the eigenvalues of A - B K at the design point (K = [Kg_q Kg_qd], plus [diag(Kp) diag(Kd)] for PID and hybrid; integral terms not included)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 73 --><ScalarVariable name="pole_closed_im[1]" valueReference="73" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 74 --><ScalarVariable name="pole_closed_im[2]" valueReference="74" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 75 --><ScalarVariable name="pole_closed_im[3]" valueReference="75" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 76 --><ScalarVariable name="pole_closed_im[4]" valueReference="76" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 77 --><ScalarVariable name="pole_closed_im[5]" valueReference="77" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 78 --><ScalarVariable name="pole_closed_im[6]" valueReference="78" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 79 --><ScalarVariable name="pole_closed_im[7]" valueReference="79" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 80 --><ScalarVariable name="pole_closed_im[8]" valueReference="80" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 81 --><ScalarVariable name="pole_closed_im[9]" valueReference="81" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 82 --><ScalarVariable name="pole_closed_im[10]" valueReference="82" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 83 --><ScalarVariable name="pole_closed_im[11]" valueReference="83" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 84 --><ScalarVariable name="pole_closed_im[12]" valueReference="84" description="Imaginary parts of the eigenvalues of A - B K at the design point" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 85 --><ScalarVariable name="pole_frozen_re[1]" valueReference="85" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 86 --><ScalarVariable name="pole_frozen_re[2]" valueReference="86" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 87 --><ScalarVariable name="pole_frozen_re[3]" valueReference="87" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 88 --><ScalarVariable name="pole_frozen_re[4]" valueReference="88" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 89 --><ScalarVariable name="pole_frozen_re[5]" valueReference="89" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 90 --><ScalarVariable name="pole_frozen_re[6]" valueReference="90" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 91 --><ScalarVariable name="pole_frozen_re[7]" valueReference="91" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 92 --><ScalarVariable name="pole_frozen_re[8]" valueReference="92" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 93 --><ScalarVariable name="pole_frozen_re[9]" valueReference="93" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 94 --><ScalarVariable name="pole_frozen_re[10]" valueReference="94" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 95 --><ScalarVariable name="pole_frozen_re[11]" valueReference="95" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 96 --><ScalarVariable name="pole_frozen_re[12]" valueReference="96" description="Real parts of the eigenvalues of A - B K with A, B linearized at the measured state (refreshed every frozen_period)" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 97 --><ScalarVariable name="pole_frozen_im[1]" valueReference="97" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 98 --><ScalarVariable name="pole_frozen_im[2]" valueReference="98" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 99 --><ScalarVariable name="pole_frozen_im[3]" valueReference="99" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 100 --><ScalarVariable name="pole_frozen_im[4]" valueReference="100" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 101 --><ScalarVariable name="pole_frozen_im[5]" valueReference="101" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 102 --><ScalarVariable name="pole_frozen_im[6]" valueReference="102" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 103 --><ScalarVariable name="pole_frozen_im[7]" valueReference="103" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 104 --><ScalarVariable name="pole_frozen_im[8]" valueReference="104" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 105 --><ScalarVariable name="pole_frozen_im[9]" valueReference="105" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 106 --><ScalarVariable name="pole_frozen_im[10]" valueReference="106" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 107 --><ScalarVariable name="pole_frozen_im[11]" valueReference="107" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 108 --><ScalarVariable name="pole_frozen_im[12]" valueReference="108" description="Imaginary parts of the frozen-time closed-loop poles" causality="output" variability="discrete" initial="calculated"><Real unit="1/s"/></ScalarVariable>
    <!-- 109 --><ScalarVariable name="mode" valueReference="109" description="Control law (1 = pid, 2 = pole_placement, 3 = hybrid)" causality="parameter" variability="fixed"><Integer min="1" max="3" start="1"/></ScalarVariable>
    <!-- 110 --><ScalarVariable name="preset" valueReference="110" description="Gain preset; paper and tuned set gains, poles, derivative, compensation and anti-windup, custom reads the parameters below (1 = paper, 2 = tuned, 3 = custom)" causality="parameter" variability="fixed"><Integer min="1" max="3" start="2"/></ScalarVariable>
    <!-- 111 --><ScalarVariable name="Kp[1]" valueReference="111" description="PID proportional gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/rad" start="450"/></ScalarVariable>
    <!-- 112 --><ScalarVariable name="Kp[2]" valueReference="112" description="PID proportional gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/rad" start="1200"/></ScalarVariable>
    <!-- 113 --><ScalarVariable name="Kp[3]" valueReference="113" description="PID proportional gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/rad" start="200"/></ScalarVariable>
    <!-- 114 --><ScalarVariable name="Kp[4]" valueReference="114" description="PID proportional gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/rad" start="120"/></ScalarVariable>
    <!-- 115 --><ScalarVariable name="Kp[5]" valueReference="115" description="PID proportional gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/rad" start="120"/></ScalarVariable>
    <!-- 116 --><ScalarVariable name="Kp[6]" valueReference="116" description="PID proportional gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/rad" start="120"/></ScalarVariable>
    <!-- 117 --><ScalarVariable name="Ki[1]" valueReference="117" description="PID integral gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="300"/></ScalarVariable>
    <!-- 118 --><ScalarVariable name="Ki[2]" valueReference="118" description="PID integral gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="1200"/></ScalarVariable>
    <!-- 119 --><ScalarVariable name="Ki[3]" valueReference="119" description="PID integral gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="500"/></ScalarVariable>
    <!-- 120 --><ScalarVariable name="Ki[4]" valueReference="120" description="PID integral gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="500"/></ScalarVariable>
    <!-- 121 --><ScalarVariable name="Ki[5]" valueReference="121" description="PID integral gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="500"/></ScalarVariable>
    <!-- 122 --><ScalarVariable name="Ki[6]" valueReference="122" description="PID integral gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="500"/></ScalarVariable>
    <!-- 123 --><ScalarVariable name="Kd[1]" valueReference="123" description="PID derivative gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m.s/rad" start="20"/></ScalarVariable>
    <!-- 124 --><ScalarVariable name="Kd[2]" valueReference="124" description="PID derivative gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m.s/rad" start="200"/></ScalarVariable>
    <!-- 125 --><ScalarVariable name="Kd[3]" valueReference="125" description="PID derivative gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m.s/rad" start="20"/></ScalarVariable>
    <!-- 126 --><ScalarVariable name="Kd[4]" valueReference="126" description="PID derivative gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m.s/rad" start="50"/></ScalarVariable>
    <!-- 127 --><ScalarVariable name="Kd[5]" valueReference="127" description="PID derivative gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m.s/rad" start="50"/></ScalarVariable>
    <!-- 128 --><ScalarVariable name="Kd[6]" valueReference="128" description="PID derivative gain (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m.s/rad" start="50"/></ScalarVariable>
    <!-- 129 --><ScalarVariable name="Kgi[1]" valueReference="129" description="Integral gain of pole placement, diagonal (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="600"/></ScalarVariable>
    <!-- 130 --><ScalarVariable name="Kgi[2]" valueReference="130" description="Integral gain of pole placement, diagonal (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="800"/></ScalarVariable>
    <!-- 131 --><ScalarVariable name="Kgi[3]" valueReference="131" description="Integral gain of pole placement, diagonal (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="300"/></ScalarVariable>
    <!-- 132 --><ScalarVariable name="Kgi[4]" valueReference="132" description="Integral gain of pole placement, diagonal (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="60"/></ScalarVariable>
    <!-- 133 --><ScalarVariable name="Kgi[5]" valueReference="133" description="Integral gain of pole placement, diagonal (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="60"/></ScalarVariable>
    <!-- 134 --><ScalarVariable name="Kgi[6]" valueReference="134" description="Integral gain of pole placement, diagonal (preset = custom)" causality="parameter" variability="fixed"><Real unit="N.m/(rad.s)" start="60"/></ScalarVariable>
    <!-- 135 --><ScalarVariable name="derivative" valueReference="135" description="Derivative action (preset = custom) (1 = error, 2 = measurement)" causality="parameter" variability="fixed"><Integer min="1" max="2" start="1"/></ScalarVariable>
    <!-- 136 --><ScalarVariable name="compensation" valueReference="136" description="Model-based torque added to the feedback (preset = custom) (1 = none, 2 = gravity, 3 = feedforward)" causality="parameter" variability="fixed"><Integer min="1" max="3" start="2"/></ScalarVariable>
    <!-- 137 --><ScalarVariable name="anti_windup" valueReference="137" description="Conditional integration while |tau| &gt; tau_max in the direction of e (preset = custom)" causality="parameter" variability="fixed"><Boolean start="true"/></ScalarVariable>
    <!-- 138 --><ScalarVariable name="tau_max[1]" valueReference="138" description="Actuator limits used by the anti-windup (Table 1)" causality="parameter" variability="fixed"><Real unit="N.m" start="206"/></ScalarVariable>
    <!-- 139 --><ScalarVariable name="tau_max[2]" valueReference="139" description="Actuator limits used by the anti-windup (Table 1)" causality="parameter" variability="fixed"><Real unit="N.m" start="206"/></ScalarVariable>
    <!-- 140 --><ScalarVariable name="tau_max[3]" valueReference="140" description="Actuator limits used by the anti-windup (Table 1)" causality="parameter" variability="fixed"><Real unit="N.m" start="206"/></ScalarVariable>
    <!-- 141 --><ScalarVariable name="tau_max[4]" valueReference="141" description="Actuator limits used by the anti-windup (Table 1)" causality="parameter" variability="fixed"><Real unit="N.m" start="73"/></ScalarVariable>
    <!-- 142 --><ScalarVariable name="tau_max[5]" valueReference="142" description="Actuator limits used by the anti-windup (Table 1)" causality="parameter" variability="fixed"><Real unit="N.m" start="54"/></ScalarVariable>
    <!-- 143 --><ScalarVariable name="tau_max[6]" valueReference="143" description="Actuator limits used by the anti-windup (Table 1)" causality="parameter" variability="fixed"><Real unit="N.m" start="28"/></ScalarVariable>
    <!-- 144 --><ScalarVariable name="payload" valueReference="144" description="Payload of the controller's own model (compensation and frozen-time poles)" causality="parameter" variability="fixed"><Real unit="kg" min="0" start="2.5"/></ScalarVariable>
    <!-- 145 --><ScalarVariable name="sample_period" valueReference="145" description="Controller sample period: in co-simulation the law runs at the first communication point of each period (every step when steps are at least this long; 0 = every step), in model exchange at time events every period (&gt; 0); 0.056 = the paper's time step" causality="parameter" variability="fixed"><Real unit="s" min="0" start="0.001"/></ScalarVariable>
    <!-- 146 --><ScalarVariable name="frozen_period" valueReference="146" description="Refresh period of the frozen-time poles; 0 = only at the start" causality="parameter" variability="fixed"><Real unit="s" min="0" start="0.1"/></ScalarVariable>
    <!-- 147 --><ScalarVariable name="traj.q_start[1]" valueReference="147" description="Trajectory start (the paper: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 148 --><ScalarVariable name="traj.q_start[2]" valueReference="148" description="Trajectory start (the paper: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 149 --><ScalarVariable name="traj.q_start[3]" valueReference="149" description="Trajectory start (the paper: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 150 --><ScalarVariable name="traj.q_start[4]" valueReference="150" description="Trajectory start (the paper: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 151 --><ScalarVariable name="traj.q_start[5]" valueReference="151" description="Trajectory start (the paper: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 152 --><ScalarVariable name="traj.q_start[6]" valueReference="152" description="Trajectory start (the paper: 1 rad on every joint)" causality="parameter" variability="fixed"><Real unit="rad" start="1"/></ScalarVariable>
    <!-- 153 --><ScalarVariable name="traj.q_goal[1]" valueReference="153" description="Trajectory goal (the paper: 1.5, 3, 4, 1.5, 1.5, 1.5 rad)" causality="parameter" variability="fixed"><Real unit="rad" start="1.5"/></ScalarVariable>
    <!-- 154 --><ScalarVariable name="traj.q_goal[2]" valueReference="154" description="Trajectory goal (the paper: 1.5, 3, 4, 1.5, 1.5, 1.5 rad)" causality="parameter" variability="fixed"><Real unit="rad" start="3"/></ScalarVariable>
    <!-- 155 --><ScalarVariable name="traj.q_goal[3]" valueReference="155" description="Trajectory goal (the paper: 1.5, 3, 4, 1.5, 1.5, 1.5 rad)" causality="parameter" variability="fixed"><Real unit="rad" start="4"/></ScalarVariable>
    <!-- 156 --><ScalarVariable name="traj.q_goal[4]" valueReference="156" description="Trajectory goal (the paper: 1.5, 3, 4, 1.5, 1.5, 1.5 rad)" causality="parameter" variability="fixed"><Real unit="rad" start="1.5"/></ScalarVariable>
    <!-- 157 --><ScalarVariable name="traj.q_goal[5]" valueReference="157" description="Trajectory goal (the paper: 1.5, 3, 4, 1.5, 1.5, 1.5 rad)" causality="parameter" variability="fixed"><Real unit="rad" start="1.5"/></ScalarVariable>
    <!-- 158 --><ScalarVariable name="traj.q_goal[6]" valueReference="158" description="Trajectory goal (the paper: 1.5, 3, 4, 1.5, 1.5, 1.5 rad)" causality="parameter" variability="fixed"><Real unit="rad" start="1.5"/></ScalarVariable>
    <!-- 159 --><ScalarVariable name="traj.t_start" valueReference="159" description="Time the motion starts" causality="parameter" variability="fixed"><Real unit="s" start="0"/></ScalarVariable>
    <!-- 160 --><ScalarVariable name="traj.duration" valueReference="160" description="Duration of the motion (&gt; 0)" causality="parameter" variability="fixed"><Real unit="s" start="5"/></ScalarVariable>
    <!-- 161 --><ScalarVariable name="traj.order" valueReference="161" description="Polynomial degree, 5 or 7 (the paper: 7)" causality="parameter" variability="fixed"><Integer min="5" max="7" start="7"/></ScalarVariable>
    <!-- 162 --><ScalarVariable name="design.q[1]" valueReference="162" description="Linearization point q* (paper section 5.3)" causality="parameter" variability="fixed"><Real unit="rad" start="1.5"/></ScalarVariable>
    <!-- 163 --><ScalarVariable name="design.q[2]" valueReference="163" description="Linearization point q* (paper section 5.3)" causality="parameter" variability="fixed"><Real unit="rad" start="0.0584"/></ScalarVariable>
    <!-- 164 --><ScalarVariable name="design.q[3]" valueReference="164" description="Linearization point q* (paper section 5.3)" causality="parameter" variability="fixed"><Real unit="rad" start="-2.142"/></ScalarVariable>
    <!-- 165 --><ScalarVariable name="design.q[4]" valueReference="165" description="Linearization point q* (paper section 5.3)" causality="parameter" variability="fixed"><Real unit="rad" start="1.5"/></ScalarVariable>
    <!-- 166 --><ScalarVariable name="design.q[5]" valueReference="166" description="Linearization point q* (paper section 5.3)" causality="parameter" variability="fixed"><Real unit="rad" start="1.5"/></ScalarVariable>
    <!-- 167 --><ScalarVariable name="design.q[6]" valueReference="167" description="Linearization point q* (paper section 5.3)" causality="parameter" variability="fixed"><Real unit="rad" start="1.5"/></ScalarVariable>
    <!-- 168 --><ScalarVariable name="design.qd[1]" valueReference="168" description="Linearization point qd*" causality="parameter" variability="fixed"><Real unit="rad/s" start="2.6"/></ScalarVariable>
    <!-- 169 --><ScalarVariable name="design.qd[2]" valueReference="169" description="Linearization point qd*" causality="parameter" variability="fixed"><Real unit="rad/s" start="2.6"/></ScalarVariable>
    <!-- 170 --><ScalarVariable name="design.qd[3]" valueReference="170" description="Linearization point qd*" causality="parameter" variability="fixed"><Real unit="rad/s" start="2.6"/></ScalarVariable>
    <!-- 171 --><ScalarVariable name="design.qd[4]" valueReference="171" description="Linearization point qd*" causality="parameter" variability="fixed"><Real unit="rad/s" start="2.6"/></ScalarVariable>
    <!-- 172 --><ScalarVariable name="design.qd[5]" valueReference="172" description="Linearization point qd*" causality="parameter" variability="fixed"><Real unit="rad/s" start="4.3"/></ScalarVariable>
    <!-- 173 --><ScalarVariable name="design.qd[6]" valueReference="173" description="Linearization point qd*" causality="parameter" variability="fixed"><Real unit="rad/s" start="5.5"/></ScalarVariable>
    <!-- 174 --><ScalarVariable name="design.qdd[1]" valueReference="174" description="Linearization point qdd*" causality="parameter" variability="fixed"><Real unit="rad/s2" start="10.4"/></ScalarVariable>
    <!-- 175 --><ScalarVariable name="design.qdd[2]" valueReference="175" description="Linearization point qdd*" causality="parameter" variability="fixed"><Real unit="rad/s2" start="10.4"/></ScalarVariable>
    <!-- 176 --><ScalarVariable name="design.qdd[3]" valueReference="176" description="Linearization point qdd*" causality="parameter" variability="fixed"><Real unit="rad/s2" start="10.4"/></ScalarVariable>
    <!-- 177 --><ScalarVariable name="design.qdd[4]" valueReference="177" description="Linearization point qdd*" causality="parameter" variability="fixed"><Real unit="rad/s2" start="10.4"/></ScalarVariable>
    <!-- 178 --><ScalarVariable name="design.qdd[5]" valueReference="178" description="Linearization point qdd*" causality="parameter" variability="fixed"><Real unit="rad/s2" start="17.3"/></ScalarVariable>
    <!-- 179 --><ScalarVariable name="design.qdd[6]" valueReference="179" description="Linearization point qdd*" causality="parameter" variability="fixed"><Real unit="rad/s2" start="22.3"/></ScalarVariable>
    <!-- 180 --><ScalarVariable name="design.payload" valueReference="180" description="Payload of the design model" causality="parameter" variability="fixed"><Real unit="kg" min="0" start="2.5"/></ScalarVariable>
    <!-- 181 --><ScalarVariable name="design.model" valueReference="181" description="Linear model the poles are placed on (preset = custom) (1 = rne, 2 = appendix1, 3 = appendix2)" causality="parameter" variability="fixed"><Integer min="1" max="3" start="1"/></ScalarVariable>
    <!-- 182 --><ScalarVariable name="design.pole_re[1]" valueReference="182" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-12"/></ScalarVariable>
    <!-- 183 --><ScalarVariable name="design.pole_re[2]" valueReference="183" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-12"/></ScalarVariable>
    <!-- 184 --><ScalarVariable name="design.pole_re[3]" valueReference="184" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-12"/></ScalarVariable>
    <!-- 185 --><ScalarVariable name="design.pole_re[4]" valueReference="185" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-12"/></ScalarVariable>
    <!-- 186 --><ScalarVariable name="design.pole_re[5]" valueReference="186" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-14"/></ScalarVariable>
    <!-- 187 --><ScalarVariable name="design.pole_re[6]" valueReference="187" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-14"/></ScalarVariable>
    <!-- 188 --><ScalarVariable name="design.pole_re[7]" valueReference="188" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-14"/></ScalarVariable>
    <!-- 189 --><ScalarVariable name="design.pole_re[8]" valueReference="189" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-14"/></ScalarVariable>
    <!-- 190 --><ScalarVariable name="design.pole_re[9]" valueReference="190" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-16"/></ScalarVariable>
    <!-- 191 --><ScalarVariable name="design.pole_re[10]" valueReference="191" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-16"/></ScalarVariable>
    <!-- 192 --><ScalarVariable name="design.pole_re[11]" valueReference="192" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-16"/></ScalarVariable>
    <!-- 193 --><ScalarVariable name="design.pole_re[12]" valueReference="193" description="Real parts of the 12 closed-loop poles to place (preset = custom); the set must be self-conjugate" causality="parameter" variability="fixed"><Real unit="1/s" start="-16"/></ScalarVariable>
    <!-- 194 --><ScalarVariable name="design.pole_im[1]" valueReference="194" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="-4"/></ScalarVariable>
    <!-- 195 --><ScalarVariable name="design.pole_im[2]" valueReference="195" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="4"/></ScalarVariable>
    <!-- 196 --><ScalarVariable name="design.pole_im[3]" valueReference="196" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="-4"/></ScalarVariable>
    <!-- 197 --><ScalarVariable name="design.pole_im[4]" valueReference="197" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="4"/></ScalarVariable>
    <!-- 198 --><ScalarVariable name="design.pole_im[5]" valueReference="198" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="-6"/></ScalarVariable>
    <!-- 199 --><ScalarVariable name="design.pole_im[6]" valueReference="199" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="6"/></ScalarVariable>
    <!-- 200 --><ScalarVariable name="design.pole_im[7]" valueReference="200" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="-6"/></ScalarVariable>
    <!-- 201 --><ScalarVariable name="design.pole_im[8]" valueReference="201" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="6"/></ScalarVariable>
    <!-- 202 --><ScalarVariable name="design.pole_im[9]" valueReference="202" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="-8"/></ScalarVariable>
    <!-- 203 --><ScalarVariable name="design.pole_im[10]" valueReference="203" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="8"/></ScalarVariable>
    <!-- 204 --><ScalarVariable name="design.pole_im[11]" valueReference="204" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="-8"/></ScalarVariable>
    <!-- 205 --><ScalarVariable name="design.pole_im[12]" valueReference="205" description="Imaginary parts of the poles to place (preset = custom)" causality="parameter" variability="fixed"><Real unit="1/s" start="8"/></ScalarVariable>
    <!-- 206 --><ScalarVariable name="telemetry" valueReference="206" description="Address of a puma-logger sidecar (host:port); empty: no telemetry" causality="parameter" variability="fixed"><String start=""/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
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
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
      <Unknown index="85" dependencies=""/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="89" dependencies=""/>
      <Unknown index="90" dependencies=""/>
      <Unknown index="91" dependencies=""/>
      <Unknown index="92" dependencies=""/>
      <Unknown index="93" dependencies=""/>
      <Unknown index="94" dependencies=""/>
      <Unknown index="95" dependencies=""/>
      <Unknown index="96" dependencies=""/>
      <Unknown index="97" dependencies=""/>
      <Unknown index="98" dependencies=""/>
      <Unknown index="99" dependencies=""/>
      <Unknown index="100" dependencies=""/>
      <Unknown index="101" dependencies=""/>
      <Unknown index="102" dependencies=""/>
      <Unknown index="103" dependencies=""/>
      <Unknown index="104" dependencies=""/>
      <Unknown index="105" dependencies=""/>
      <Unknown index="106" dependencies=""/>
      <Unknown index="107" dependencies=""/>
      <Unknown index="108" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="13" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 109 110 111 123 135 136 144 145 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="14" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 109 110 112 124 135 136 144 145 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="15" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 109 110 113 125 135 136 144 145 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="16" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 109 110 114 126 135 136 145 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="17" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 109 110 115 127 135 136 145 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="18" dependencies="1 2 3 4 5 6 7 8 9 10 11 12 109 110 116 128 135 136 145 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="19" dependencies="147 153 159 160 161"/>
      <Unknown index="20" dependencies="148 154 159 160 161"/>
      <Unknown index="21" dependencies="149 155 159 160 161"/>
      <Unknown index="22" dependencies="150 156 159 160 161"/>
      <Unknown index="23" dependencies="151 157 159 160 161"/>
      <Unknown index="24" dependencies="152 158 159 160 161"/>
      <Unknown index="25" dependencies="147 153 159 160 161"/>
      <Unknown index="26" dependencies="148 154 159 160 161"/>
      <Unknown index="27" dependencies="149 155 159 160 161"/>
      <Unknown index="28" dependencies="150 156 159 160 161"/>
      <Unknown index="29" dependencies="151 157 159 160 161"/>
      <Unknown index="30" dependencies="152 158 159 160 161"/>
      <Unknown index="31" dependencies="1 147 153 159 160 161"/>
      <Unknown index="32" dependencies="2 148 154 159 160 161"/>
      <Unknown index="33" dependencies="3 149 155 159 160 161"/>
      <Unknown index="34" dependencies="4 150 156 159 160 161"/>
      <Unknown index="35" dependencies="5 151 157 159 160 161"/>
      <Unknown index="36" dependencies="6 152 158 159 160 161"/>
      <Unknown index="37" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="38" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="39" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="40" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="41" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="42" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="43" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="44" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="45" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="46" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="47" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="48" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="49" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="50" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="51" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="52" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="53" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="54" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="55" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="56" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="57" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="58" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="59" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="60" dependencies="110 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181"/>
      <Unknown index="61" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="62" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="63" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="64" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="65" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="66" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="67" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="68" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="69" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="70" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="71" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="72" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="73" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="74" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="75" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="76" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="77" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="78" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="79" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="80" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="81" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="82" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="83" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="84" dependencies="109 110 111 112 113 114 115 116 123 124 125 126 127 128 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="85" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="86" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="87" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="88" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="89" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="90" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="91" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="92" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="93" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="94" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="95" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="96" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="97" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="98" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="99" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="100" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="101" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="102" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="103" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="104" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="105" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="106" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="107" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
      <Unknown index="108" dependencies="1 2 3 4 5 7 8 9 10 11 12 109 110 111 112 113 114 115 116 123 124 125 126 127 128 144 147 148 149 150 151 152 153 154 155 156 157 158 159 160 161 162 163 164 165 166 168 169 170 171 172 173 174 175 176 177 178 179 180 181 182 183 184 185 186 187 188 189 190 191 192 193 194 195 196 197 198 199 200 201 202 203 204 205"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
