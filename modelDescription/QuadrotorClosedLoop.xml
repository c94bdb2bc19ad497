<?xml version="1.0" encoding="UTF-8"?>
<!--
  Source of the QuadrotorClosedLoop modelDescription. build.rs reads this file, checks it, derives the
  Rust variable table from it, and writes the shipped modelDescription.xml with:
    - guid="@GUID@" replaced by a GUID derived from this file's content;
    - the <ModelStructure> rebuilt from the <Unknown name=... dependencies=...> entries below
      (names instead of indices; "@inputs" means every input), plus a generated InitialUnknowns.
  Value references are 0..N-1 in declaration order (the build fails otherwise).
  The <Group> elements of <VendorAnnotations> (tool fmi2-codegen) name Real variables that the
  generated Rust also shows as one repr(C) struct (docs/architecture.md); they are shipped as
  written (other tools ignore a tool annotation that is not theirs).
-->
<fmiModelDescription
  fmiVersion="2.0"
  modelName="QuadrotorClosedLoop"
  guid="@GUID@"
  description="The whole paper loop in one FMU: reference trajectory, sliding mode controller with online BP tuning, and the quadrotor plant, sampled at an internal control period in the order of the three-FMU co-simulation (bit-identical to it); outputs the sample at each communication point and running tracking metrics; optional plant options (rigid-body dynamics, rotors with the mixer, drag, wind, sensor noise and delay, floor, vehicle presets; all off by default)"
  generationTool="quadrotor-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="QuadrotorClosedLoop"
    needsExecutionTool="false"
    canHandleVariableCommunicationStepSize="true"
    canInterpolateInputs="false"
    maxOutputDerivativeOrder="0"
    canRunAsynchronuously="false"
    canBeInstantiatedOnlyOncePerProcess="false"
    canNotUseMemoryManagementFunctions="true"
    canGetAndSetFMUstate="true"
    canSerializeFMUstate="true"
    providesDirectionalDerivative="false"/>

  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/></Unit>
    <Unit name="m/s"><BaseUnit m="1" s="-1"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="rad/s3"><BaseUnit rad="1" s="-3"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="m2.s"><BaseUnit m="2" s="1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N.s2/m2"><BaseUnit kg="1" m="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.s2/rad2"><BaseUnit kg="1" m="1" rad="-2"/></Unit>
    <Unit name="N.m.s2/rad2"><BaseUnit kg="1" m="2" rad="-2"/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Method">
      <Enumeration>
        <Item name="two_smc" value="1" description="2-SMC: fixed gains, zero desired roll and pitch"/>
        <Item name="standard_bp" value="2" description="Standard BP network tuning (Eq 15), zero desired roll and pitch"/>
        <Item name="improved_bp" value="3" description="Improved BP (variable learning rate and momentum, Eq 18-20) with decoupled desired roll and pitch (Eq 6-7)"/>
        <Item name="se3" value="4" description="Not part of the paper: the geometric SE(3) tracking controller of Lee, Leok and McClamroch (2010), gains from the nominal model (docs/equations.md section 8.8)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Profile">
      <Enumeration>
        <Item name="paper" value="1" description="The paper: its law and Table 2 gains, every option beyond the paper off"/>
        <Item name="deployable" value="2" description="Every option on, with gains and limits for a realistic vehicle scaled by the nominal mass and inertia (docs/equations.md section 8.10); a parameter the host sets keeps its value"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Dynamics">
      <Enumeration>
        <Item name="paper" value="1" description="The paper's Euler-angle-rate model (docs/equations.md section 1)"/>
        <Item name="rigid_body" value="2" description="Newton-Euler with body rates and a unit quaternion (docs/plant-options.md section 1)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Actuation">
      <Enumeration>
        <Item name="direct" value="1" description="U1..U4 act directly (the paper)"/>
        <Item name="rotors" value="2" description="Rotor speed commands w1..w4 from the mixer through the motor model (docs/plant-options.md section 2)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Vehicle">
      <Enumeration>
        <Item name="paper" value="1" description="The explicit airframe parameters (default: the paper's Table 1)"/>
        <Item name="px4_sih_1kg" value="2" description="PX4's simulation-in-hardware 1 kg quad-X (docs/plant-options.md section 8)"/>
        <Item name="crazyflie2" value="3" description="A Crazyflie 2.x-class nano quadrotor (docs/plant-options.md section 8)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="TurbulenceForm">
      <Enumeration>
        <Item name="mil_f_8785c" value="1" description="MIL-F-8785C Dryden: first order for u, second order for v and w"/>
        <Item name="first_order" value="2" description="First-order shaping filters for all three components"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors: rejected calls and values, failed steps"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logAll" description="Every call (debug logging)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="60" stepSize="0.01"/>

  <VendorAnnotations>
    <Tool name="fmi2-codegen">
      <Groups>
        <Group name="state" type="State" description="The plant state X: position x, y, z (inertial frame), Euler angles phi, theta, psi, then their rates (docs/equations.md section 1)" variables="x y z phi theta psi x_dot y_dot z_dot phi_dot theta_dot psi_dot"/>
        <Group name="plant_options" type="PlantOptionReals" description="The Real plant options shared by QuadrotorPlant and QuadrotorClosedLoop: rotor model, drag, wind, gust, turbulence and sensor noise (docs/plant-options.md sections 2 to 5)" variables="rotor1_x rotor1_y rotor2_x rotor2_y rotor3_x rotor3_y rotor4_x rotor4_y k_thrust k_torque tau_motor w_min w_max drag_lin_x drag_lin_y drag_lin_z drag_quad_x drag_quad_y drag_quad_z drag_ang_x drag_ang_y drag_ang_z wind_mean_x wind_mean_y wind_mean_z gust_start gust_duration gust_amp_x gust_amp_y gust_amp_z turb_sigma_u turb_sigma_v turb_sigma_w turb_length_u turb_length_v turb_length_w turb_airspeed turb_sample noise_pos noise_angle noise_vel noise_rate"/>
        <Group name="gains" type="ControllerGainReals" description="The controller gains shared by SmcBpController and QuadrotorClosedLoop: Table 2 (beta, eps, c3 c4 c7 c8, k_pos k_vel), the start gains, the tuning constants and bounds, the thrust floor (docs/equations.md sections 3 to 5)" variables="beta_z beta_psi beta_phi beta_theta eps_phi eps_theta c3 c4 c7 c8 k_pos k_vel c_z0 eps_z0 c_psi0 eps_psi0 alpha_z0 alpha_psi0 k_inc k_dec alpha_max eta c_min c_max eps_min eps_max thrust_floor"/>
      </Groups>
    </Tool>
  </VendorAnnotations>

  <ModelVariables>
    <!-- states of the true plant: outputs whose start values are the initial state (sample X_k at the communication point) -->
    <ScalarVariable name="x" valueReference="0" causality="output" variability="continuous" initial="exact" description="Position x, inertial frame"><Real unit="m" start="0" min="-10000" max="10000"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="output" variability="continuous" initial="exact" description="Position y, inertial frame"><Real unit="m" start="0" min="-10000" max="10000"/></ScalarVariable>
    <ScalarVariable name="z" valueReference="2" causality="output" variability="continuous" initial="exact" description="Height z, inertial frame, up"><Real unit="m" start="0" min="-10000" max="10000"/></ScalarVariable>
    <ScalarVariable name="phi" valueReference="3" causality="output" variability="continuous" initial="exact" description="Roll angle"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="theta" valueReference="4" causality="output" variability="continuous" initial="exact" description="Pitch angle"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="psi" valueReference="5" causality="output" variability="continuous" initial="exact" description="Yaw angle"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="x_dot" valueReference="6" causality="output" variability="continuous" initial="exact" description="Velocity dx/dt"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="y_dot" valueReference="7" causality="output" variability="continuous" initial="exact" description="Velocity dy/dt"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="z_dot" valueReference="8" causality="output" variability="continuous" initial="exact" description="Velocity dz/dt"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="phi_dot" valueReference="9" causality="output" variability="continuous" initial="exact" description="Roll rate (Euler-angle rate)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="10" causality="output" variability="continuous" initial="exact" description="Pitch rate (Euler-angle rate)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="psi_dot" valueReference="11" causality="output" variability="continuous" initial="exact" description="Yaw rate (Euler-angle rate)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <!-- the sample at the communication point t_k: reference, controller outputs and diagnostics (as the three-FMU loop reads them at t_k) -->
    <ScalarVariable name="x_d" valueReference="12" causality="output" variability="continuous" initial="calculated" description="Desired x position at the current sample (trajectory evaluated at t_k = t_0 + k*control_period)"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="y_d" valueReference="13" causality="output" variability="continuous" initial="calculated" description="Desired y position at the current sample (trajectory evaluated at t_k = t_0 + k*control_period)"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="z_d" valueReference="14" causality="output" variability="continuous" initial="calculated" description="Desired z position at the current sample (trajectory evaluated at t_k = t_0 + k*control_period)"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="psi_d" valueReference="15" causality="output" variability="continuous" initial="calculated" description="Desired yaw angle at the current sample (trajectory evaluated at t_k = t_0 + k*control_period)"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="U1" valueReference="16" causality="output" variability="continuous" initial="calculated" description="Total thrust U1 (Eq 11)"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="U2" valueReference="17" causality="output" variability="continuous" initial="calculated" description="Roll input U2 (Eq 11, corrected)"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="U3" valueReference="18" causality="output" variability="continuous" initial="calculated" description="Pitch input U3 (Eq 11, corrected)"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="U4" valueReference="19" causality="output" variability="continuous" initial="calculated" description="Yaw input U4 (Eq 11)"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="s_z" valueReference="20" causality="output" variability="continuous" initial="calculated" description="Height sliding variable s_z = c_z e_z + de_z (Eq 8)"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="s_phi" valueReference="21" causality="output" variability="continuous" initial="calculated" description="Roll/y sliding variable s_phi (Eq 9)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="s_theta" valueReference="22" causality="output" variability="continuous" initial="calculated" description="Pitch/x sliding variable s_theta (Eq 9)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="s_psi" valueReference="23" causality="output" variability="continuous" initial="calculated" description="Yaw sliding variable s_psi (Eq 8)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="c_z" valueReference="24" causality="output" variability="continuous" initial="calculated" description="Height manifold coefficient c_z that produced the current U"><Real unit="1/s"/></ScalarVariable>
    <ScalarVariable name="eps_z" valueReference="25" causality="output" variability="continuous" initial="calculated" description="Height reaching gain eps_z that produced the current U"><Real unit="m/s2"/></ScalarVariable>
    <ScalarVariable name="c_psi" valueReference="26" causality="output" variability="continuous" initial="calculated" description="Yaw manifold coefficient c_psi that produced the current U"><Real unit="1/s"/></ScalarVariable>
    <ScalarVariable name="eps_psi" valueReference="27" causality="output" variability="continuous" initial="calculated" description="Yaw reaching gain eps_psi that produced the current U"><Real unit="rad/s2"/></ScalarVariable>
    <ScalarVariable name="alpha_z" valueReference="28" causality="output" variability="continuous" initial="calculated" description="Current learning rate of the height channel (Eq 18)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="alpha_psi" valueReference="29" causality="output" variability="continuous" initial="calculated" description="Current learning rate of the yaw channel (Eq 18)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="phi_d" valueReference="30" causality="output" variability="continuous" initial="calculated" description="Desired roll angle (Eq 6; 0 for 2-SMC and standard BP)"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="theta_d" valueReference="31" causality="output" variability="continuous" initial="calculated" description="Desired pitch angle (Eq 7; 0 for 2-SMC and standard BP)"><Real unit="rad"/></ScalarVariable>
    <!-- running metrics over the internal samples k = 0..K taken so far, the current one (t_K = the communication point) included -->
    <ScalarVariable name="ise_x" valueReference="32" causality="output" variability="continuous" initial="calculated" description="Integrated squared x tracking error: sum over the samples k = 0..K of (x_d,k - x_k)^2 * control_period"><Real unit="m2.s"/></ScalarVariable>
    <ScalarVariable name="ise_y" valueReference="33" causality="output" variability="continuous" initial="calculated" description="Integrated squared y tracking error: sum over the samples k = 0..K of (y_d,k - y_k)^2 * control_period"><Real unit="m2.s"/></ScalarVariable>
    <ScalarVariable name="ise_z" valueReference="34" causality="output" variability="continuous" initial="calculated" description="Integrated squared z tracking error: sum over the samples k = 0..K of (z_d,k - z_k)^2 * control_period"><Real unit="m2.s"/></ScalarVariable>
    <ScalarVariable name="tv_U1" valueReference="35" causality="output" variability="continuous" initial="calculated" description="Total variation of U1: sum over the samples k = 1..K of |U1_k - U1_(k-1)|"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="tv_U2" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Total variation of U2: sum over the samples k = 1..K of |U2_k - U2_(k-1)|"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="tv_U3" valueReference="37" causality="output" variability="continuous" initial="calculated" description="Total variation of U3: sum over the samples k = 1..K of |U3_k - U3_(k-1)|"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="tv_U4" valueReference="38" causality="output" variability="continuous" initial="calculated" description="Total variation of U4: sum over the samples k = 1..K of |U4_k - U4_(k-1)|"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="n_samples" valueReference="39" causality="output" variability="discrete" initial="calculated" description="Number of internal samples taken so far, K + 1 (the sample at the communication point included); a Real holding a whole number (exact up to 2^53), so that every output of this FMU is a Real"><Real unit="1"/></ScalarVariable>
    <!-- parameters of the loop -->
    <ScalarVariable name="control_period" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="Internal sample period of the loop (trajectory, controller, plant step); a communication step must be a whole multiple of it within 1e-9 relative"><Real unit="s" start="0.001" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="method" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="Control method: 1 two_smc (fixed gains, zero desired roll/pitch), 2 standard_bp (Eq 15 tuning, zero desired roll/pitch), 3 improved_bp (the paper's method), 4 se3 (not part of the paper: the geometric SE(3) tracking controller of Lee, Leok and McClamroch 2010, gains from the nominal model, docs/equations.md section 8.8)"><Enumeration declaredType="Method" start="3"/></ScalarVariable>
    <!-- the TRUE plant (paper Table 1 defaults), as QuadrotorPlant -->
    <ScalarVariable name="m" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="True plant: mass"><Real unit="kg" start="1.1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="l" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="True plant: arm length from the centre to a rotor"><Real unit="m" start="0.21" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="Ix" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="True plant: moment of inertia about the body x axis"><Real unit="kg.m2" start="1.22" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="Iy" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="True plant: moment of inertia about the body y axis"><Real unit="kg.m2" start="1.22" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="Iz" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="True plant: moment of inertia about the body z axis"><Real unit="kg.m2" start="2.2" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="g" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="True plant: gravitational acceleration"><Real unit="m/s2" start="9.8" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="d" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="True plant: yaw-moment coefficient: yaw torque = d*U4"><Real unit="m" start="1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="max_step" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Largest RK4 sub-step of the plant; each control period is split into ceil(control_period/max_step) equal sub-steps"><Real unit="s" start="0.001" min="5e-324"/></ScalarVariable>
    <!-- the controller's NOMINAL model (Table 1 defaults; may differ from the true plant); ctrl_m, ctrl_Ix, ctrl_Iy, ctrl_Iz are tunable (e.g. a payload change): set while stepping, they act from the current sample on, and the tuner keeps its adapted state -->
    <ScalarVariable name="ctrl_m" valueReference="50" causality="parameter" variability="tunable" initial="exact" description="Nominal mass used by the control law"><Real unit="kg" start="1.1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="ctrl_l" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Nominal arm length"><Real unit="m" start="0.21" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="ctrl_Ix" valueReference="52" causality="parameter" variability="tunable" initial="exact" description="Nominal moment of inertia about x"><Real unit="kg.m2" start="1.22" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="ctrl_Iy" valueReference="53" causality="parameter" variability="tunable" initial="exact" description="Nominal moment of inertia about y"><Real unit="kg.m2" start="1.22" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="ctrl_Iz" valueReference="54" causality="parameter" variability="tunable" initial="exact" description="Nominal moment of inertia about z"><Real unit="kg.m2" start="2.2" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="ctrl_g" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Nominal gravitational acceleration"><Real unit="m/s2" start="9.8" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="ctrl_d" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="Nominal yaw-moment coefficient"><Real unit="m" start="1" min="5e-324"/></ScalarVariable>
    <!-- controller gains and tuning (Table 2), as SmcBpController; all tunable but the start values c_z0, eps_z0, c_psi0, eps_psi0 (docs/simulink.md, tunable parameters) -->
    <ScalarVariable name="beta_z" valueReference="57" causality="parameter" variability="tunable" initial="exact" description="Height reaching-law gain beta_z (Table 2)"><Real unit="1/s" start="0.3" min="0"/></ScalarVariable>
    <ScalarVariable name="beta_psi" valueReference="58" causality="parameter" variability="tunable" initial="exact" description="Yaw reaching-law gain beta_psi (Table 2)"><Real unit="1/s" start="2" min="0"/></ScalarVariable>
    <ScalarVariable name="beta_phi" valueReference="59" causality="parameter" variability="tunable" initial="exact" description="Roll reaching-law gain beta_phi (Table 2)"><Real unit="1/s" start="5" min="0"/></ScalarVariable>
    <ScalarVariable name="beta_theta" valueReference="60" causality="parameter" variability="tunable" initial="exact" description="Pitch reaching-law gain beta_theta (Table 2)"><Real unit="1/s" start="5" min="0"/></ScalarVariable>
    <ScalarVariable name="eps_phi" valueReference="61" causality="parameter" variability="tunable" initial="exact" description="Roll reaching-law gain eps_phi (Table 2)"><Real unit="rad/s2" start="0.5" min="0"/></ScalarVariable>
    <ScalarVariable name="eps_theta" valueReference="62" causality="parameter" variability="tunable" initial="exact" description="Pitch reaching-law gain eps_theta (Table 2)"><Real unit="rad/s2" start="0.5" min="0"/></ScalarVariable>
    <ScalarVariable name="c3" valueReference="63" causality="parameter" variability="tunable" initial="exact" description="Roll manifold coefficient c3 (Eq 10, Table 2)"><Real unit="1/s" start="6"/></ScalarVariable>
    <ScalarVariable name="c4" valueReference="64" causality="parameter" variability="tunable" initial="exact" description="Roll manifold coefficient c4 (Eq 10, Table 2)"><Real unit="1" start="1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="c7" valueReference="65" causality="parameter" variability="tunable" initial="exact" description="Pitch manifold coefficient c7 (Eq 10, Table 2)"><Real unit="1/s" start="6"/></ScalarVariable>
    <ScalarVariable name="c8" valueReference="66" causality="parameter" variability="tunable" initial="exact" description="Pitch manifold coefficient c8 (Eq 10, Table 2)"><Real unit="1" start="1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="k_pos" valueReference="67" causality="parameter" variability="tunable" initial="exact" description="Numerator of c1 = -k_pos m/(T cos psi) and c5 = k_pos m/(T cos phi cos psi) (Eq 10)"><Real unit="rad/s3" start="6"/></ScalarVariable>
    <ScalarVariable name="k_vel" valueReference="68" causality="parameter" variability="tunable" initial="exact" description="Numerator of c2 = -k_vel m/(T cos psi) and c6 = k_vel m/(T cos phi cos psi) (Eq 10)"><Real unit="rad/s2" start="11"/></ScalarVariable>
    <ScalarVariable name="c_z0" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="Start value c_z,0 of the height manifold coefficient (Table 2)"><Real unit="1/s" start="0.1"/></ScalarVariable>
    <ScalarVariable name="eps_z0" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="Start value eps_z,0 (Table 2)"><Real unit="m/s2" start="0.1"/></ScalarVariable>
    <ScalarVariable name="c_psi0" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="Start value c_psi,0 of the yaw manifold coefficient (Table 2)"><Real unit="1/s" start="0.1"/></ScalarVariable>
    <ScalarVariable name="eps_psi0" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="Start value eps_psi,0 (Table 2)"><Real unit="rad/s2" start="0.1"/></ScalarVariable>
    <ScalarVariable name="alpha_z0" valueReference="73" causality="parameter" variability="tunable" initial="exact" description="Base learning rate alpha_z,0 of the height channel (Table 2)"><Real unit="1" start="0.01" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="alpha_psi0" valueReference="74" causality="parameter" variability="tunable" initial="exact" description="Base learning rate alpha_psi,0 of the yaw channel (Table 2)"><Real unit="1" start="0.1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="k_inc" valueReference="75" causality="parameter" variability="tunable" initial="exact" description="Learning-rate increase factor k_inc (Eq 18)"><Real unit="1" start="1.1" min="1"/></ScalarVariable>
    <ScalarVariable name="k_dec" valueReference="76" causality="parameter" variability="tunable" initial="exact" description="Learning-rate decrease factor k_dec (Eq 18)"><Real unit="1" start="0.9" min="5e-324" max="0.9999999999999999"/></ScalarVariable>
    <ScalarVariable name="alpha_max" valueReference="77" causality="parameter" variability="tunable" initial="exact" description="Upper bound of the learning rate as a multiple of alpha0"><Real unit="1" start="10" min="1"/></ScalarVariable>
    <ScalarVariable name="eta" valueReference="78" causality="parameter" variability="tunable" initial="exact" description="Momentum factor eta (Eq 19-20)"><Real unit="1" start="0.5" min="0" max="0.9999999999999999"/></ScalarVariable>
    <ScalarVariable name="c_min" valueReference="79" causality="parameter" variability="tunable" initial="exact" description="Lower projection bound of c_z and c_psi"><Real unit="1/s" start="0.05" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="c_max" valueReference="80" causality="parameter" variability="tunable" initial="exact" description="Upper projection bound of c_z and c_psi"><Real unit="1/s" start="10"/></ScalarVariable>
    <ScalarVariable name="eps_min" valueReference="81" causality="parameter" variability="tunable" initial="exact" description="Lower projection bound of eps_z and eps_psi (in their own units)"><Real unit="1" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="eps_max" valueReference="82" causality="parameter" variability="tunable" initial="exact" description="Upper projection bound of eps_z and eps_psi (in their own units)"><Real unit="1" start="10"/></ScalarVariable>
    <ScalarVariable name="thrust_floor" valueReference="83" causality="parameter" variability="tunable" initial="exact" description="Floor of U1 in Eq 10's denominators, as a fraction of m g"><Real unit="1" start="0.5" min="5e-324" max="1"/></ScalarVariable>
    <!-- reference trajectory waypoints (Table 3 defaults), as ReferenceTrajectory -->
    <ScalarVariable name="n_waypoints" valueReference="84" causality="parameter" variability="fixed" initial="exact" description="Number of waypoints used, the start (waypoint 0) included"><Integer start="6" min="1" max="10"/></ScalarVariable>
    <ScalarVariable name="wp0_t" valueReference="85" causality="parameter" variability="fixed" initial="exact" description="Time at which the start point is reached (strictly increasing over the used waypoints)"><Real unit="s" start="0"/></ScalarVariable>
    <ScalarVariable name="wp0_x" valueReference="86" causality="parameter" variability="fixed" initial="exact" description="x of the start point"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="wp0_y" valueReference="87" causality="parameter" variability="fixed" initial="exact" description="y of the start point"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="wp0_z" valueReference="88" causality="parameter" variability="fixed" initial="exact" description="z of the start point"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="wp0_psi" valueReference="89" causality="parameter" variability="fixed" initial="exact" description="Yaw of the start point"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="wp1_t" valueReference="90" causality="parameter" variability="fixed" initial="exact" description="Time at which the waypoint 1 is reached (strictly increasing over the used waypoints)"><Real unit="s" start="10"/></ScalarVariable>
    <ScalarVariable name="wp1_x" valueReference="91" causality="parameter" variability="fixed" initial="exact" description="x of the waypoint 1"><Real unit="m" start="0.3"/></ScalarVariable>
    <ScalarVariable name="wp1_y" valueReference="92" causality="parameter" variability="fixed" initial="exact" description="y of the waypoint 1"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp1_z" valueReference="93" causality="parameter" variability="fixed" initial="exact" description="z of the waypoint 1"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp1_psi" valueReference="94" causality="parameter" variability="fixed" initial="exact" description="Yaw of the waypoint 1"><Real unit="rad" start="0.5"/></ScalarVariable>
    <ScalarVariable name="wp2_t" valueReference="95" causality="parameter" variability="fixed" initial="exact" description="Time at which the waypoint 2 is reached (strictly increasing over the used waypoints)"><Real unit="s" start="20"/></ScalarVariable>
    <ScalarVariable name="wp2_x" valueReference="96" causality="parameter" variability="fixed" initial="exact" description="x of the waypoint 2"><Real unit="m" start="0.3"/></ScalarVariable>
    <ScalarVariable name="wp2_y" valueReference="97" causality="parameter" variability="fixed" initial="exact" description="y of the waypoint 2"><Real unit="m" start="0.3"/></ScalarVariable>
    <ScalarVariable name="wp2_z" valueReference="98" causality="parameter" variability="fixed" initial="exact" description="z of the waypoint 2"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp2_psi" valueReference="99" causality="parameter" variability="fixed" initial="exact" description="Yaw of the waypoint 2"><Real unit="rad" start="0.5"/></ScalarVariable>
    <ScalarVariable name="wp3_t" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="Time at which the waypoint 3 is reached (strictly increasing over the used waypoints)"><Real unit="s" start="30"/></ScalarVariable>
    <ScalarVariable name="wp3_x" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="x of the waypoint 3"><Real unit="m" start="0.3"/></ScalarVariable>
    <ScalarVariable name="wp3_y" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="y of the waypoint 3"><Real unit="m" start="0.3"/></ScalarVariable>
    <ScalarVariable name="wp3_z" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="z of the waypoint 3"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp3_psi" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="Yaw of the waypoint 3"><Real unit="rad" start="0.5"/></ScalarVariable>
    <ScalarVariable name="wp4_t" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="Time at which the waypoint 4 is reached (strictly increasing over the used waypoints)"><Real unit="s" start="40"/></ScalarVariable>
    <ScalarVariable name="wp4_x" valueReference="106" causality="parameter" variability="fixed" initial="exact" description="x of the waypoint 4"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp4_y" valueReference="107" causality="parameter" variability="fixed" initial="exact" description="y of the waypoint 4"><Real unit="m" start="0.3"/></ScalarVariable>
    <ScalarVariable name="wp4_z" valueReference="108" causality="parameter" variability="fixed" initial="exact" description="z of the waypoint 4"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp4_psi" valueReference="109" causality="parameter" variability="fixed" initial="exact" description="Yaw of the waypoint 4"><Real unit="rad" start="0.5"/></ScalarVariable>
    <ScalarVariable name="wp5_t" valueReference="110" causality="parameter" variability="fixed" initial="exact" description="Time at which the waypoint 5 is reached (strictly increasing over the used waypoints)"><Real unit="s" start="50"/></ScalarVariable>
    <ScalarVariable name="wp5_x" valueReference="111" causality="parameter" variability="fixed" initial="exact" description="x of the waypoint 5"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp5_y" valueReference="112" causality="parameter" variability="fixed" initial="exact" description="y of the waypoint 5"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp5_z" valueReference="113" causality="parameter" variability="fixed" initial="exact" description="z of the waypoint 5"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp5_psi" valueReference="114" causality="parameter" variability="fixed" initial="exact" description="Yaw of the waypoint 5"><Real unit="rad" start="0.5"/></ScalarVariable>
    <ScalarVariable name="wp6_t" valueReference="115" causality="parameter" variability="fixed" initial="exact" description="Time at which the waypoint 6 is reached (strictly increasing over the used waypoints)"><Real unit="s" start="60"/></ScalarVariable>
    <ScalarVariable name="wp6_x" valueReference="116" causality="parameter" variability="fixed" initial="exact" description="x of the waypoint 6"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp6_y" valueReference="117" causality="parameter" variability="fixed" initial="exact" description="y of the waypoint 6"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp6_z" valueReference="118" causality="parameter" variability="fixed" initial="exact" description="z of the waypoint 6"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp6_psi" valueReference="119" causality="parameter" variability="fixed" initial="exact" description="Yaw of the waypoint 6"><Real unit="rad" start="0.5"/></ScalarVariable>
    <ScalarVariable name="wp7_t" valueReference="120" causality="parameter" variability="fixed" initial="exact" description="Time at which the waypoint 7 is reached (strictly increasing over the used waypoints)"><Real unit="s" start="70"/></ScalarVariable>
    <ScalarVariable name="wp7_x" valueReference="121" causality="parameter" variability="fixed" initial="exact" description="x of the waypoint 7"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp7_y" valueReference="122" causality="parameter" variability="fixed" initial="exact" description="y of the waypoint 7"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp7_z" valueReference="123" causality="parameter" variability="fixed" initial="exact" description="z of the waypoint 7"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp7_psi" valueReference="124" causality="parameter" variability="fixed" initial="exact" description="Yaw of the waypoint 7"><Real unit="rad" start="0.5"/></ScalarVariable>
    <ScalarVariable name="wp8_t" valueReference="125" causality="parameter" variability="fixed" initial="exact" description="Time at which the waypoint 8 is reached (strictly increasing over the used waypoints)"><Real unit="s" start="80"/></ScalarVariable>
    <ScalarVariable name="wp8_x" valueReference="126" causality="parameter" variability="fixed" initial="exact" description="x of the waypoint 8"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp8_y" valueReference="127" causality="parameter" variability="fixed" initial="exact" description="y of the waypoint 8"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp8_z" valueReference="128" causality="parameter" variability="fixed" initial="exact" description="z of the waypoint 8"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp8_psi" valueReference="129" causality="parameter" variability="fixed" initial="exact" description="Yaw of the waypoint 8"><Real unit="rad" start="0.5"/></ScalarVariable>
    <ScalarVariable name="wp9_t" valueReference="130" causality="parameter" variability="fixed" initial="exact" description="Time at which the waypoint 9 is reached (strictly increasing over the used waypoints)"><Real unit="s" start="90"/></ScalarVariable>
    <ScalarVariable name="wp9_x" valueReference="131" causality="parameter" variability="fixed" initial="exact" description="x of the waypoint 9"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp9_y" valueReference="132" causality="parameter" variability="fixed" initial="exact" description="y of the waypoint 9"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp9_z" valueReference="133" causality="parameter" variability="fixed" initial="exact" description="z of the waypoint 9"><Real unit="m" start="0.6"/></ScalarVariable>
    <ScalarVariable name="wp9_psi" valueReference="134" causality="parameter" variability="fixed" initial="exact" description="Yaw of the waypoint 9"><Real unit="rad" start="0.5"/></ScalarVariable>
    <!-- outputs of the plant options (issue 14; docs/plant-options.md section 12): the true plant at the current sample, the mixer, and running metrics over the internal samples k = 0..K -->
    <ScalarVariable name="p" valueReference="135" causality="output" variability="continuous" initial="calculated" description="Body rate p of the true plant at the current sample (body frame, FLU)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="136" causality="output" variability="continuous" initial="calculated" description="Body rate q of the true plant at the current sample (body frame, FLU)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="r" valueReference="137" causality="output" variability="continuous" initial="calculated" description="Body rate r of the true plant at the current sample (body frame, FLU)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="q0" valueReference="138" causality="output" variability="continuous" initial="calculated" description="Attitude quaternion of the true plant at the current sample, scalar part (scalar first, body to world)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="q1" valueReference="139" causality="output" variability="continuous" initial="calculated" description="Attitude quaternion of the true plant at the current sample, x part (scalar first, body to world)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="q2" valueReference="140" causality="output" variability="continuous" initial="calculated" description="Attitude quaternion of the true plant at the current sample, y part (scalar first, body to world)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="q3" valueReference="141" causality="output" variability="continuous" initial="calculated" description="Attitude quaternion of the true plant at the current sample, z part (scalar first, body to world)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="rotor1_speed" valueReference="142" causality="output" variability="continuous" initial="calculated" description="Rotor 1 speed of the true plant at the current sample (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="rotor2_speed" valueReference="143" causality="output" variability="continuous" initial="calculated" description="Rotor 2 speed of the true plant at the current sample (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="rotor3_speed" valueReference="144" causality="output" variability="continuous" initial="calculated" description="Rotor 3 speed of the true plant at the current sample (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="rotor4_speed" valueReference="145" causality="output" variability="continuous" initial="calculated" description="Rotor 4 speed of the true plant at the current sample (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="w1" valueReference="146" causality="output" variability="continuous" initial="calculated" description="Rotor 1 speed command of the current sample: the mixer's answer to U1, ctrl_l U2, ctrl_l U3, ctrl_d U4 within the rotor speed limits (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="w2" valueReference="147" causality="output" variability="continuous" initial="calculated" description="Rotor 2 speed command of the current sample: the mixer's answer to U1, ctrl_l U2, ctrl_l U3, ctrl_d U4 within the rotor speed limits (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="w3" valueReference="148" causality="output" variability="continuous" initial="calculated" description="Rotor 3 speed command of the current sample: the mixer's answer to U1, ctrl_l U2, ctrl_l U3, ctrl_d U4 within the rotor speed limits (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="w4" valueReference="149" causality="output" variability="continuous" initial="calculated" description="Rotor 4 speed command of the current sample: the mixer's answer to U1, ctrl_l U2, ctrl_l U3, ctrl_d U4 within the rotor speed limits (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="rotors_saturated" valueReference="150" causality="output" variability="continuous" initial="calculated" description="1 when the mixer could not meet U of the current sample within the rotor speed limits (yaw given up first, then roll/pitch scaled), else 0 (actuation = rotors; always 0 under direct actuation); a Real so that hosts reading every output with fmi2GetReal work"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="sat_fraction" valueReference="151" causality="output" variability="continuous" initial="calculated" description="Fraction of the internal samples k = 0..K with rotors_saturated = 1"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="max_abs_ex" valueReference="152" causality="output" variability="continuous" initial="calculated" description="Largest |x_d,k - x_k| over the internal samples k = 0..K (true state)"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="max_abs_ey" valueReference="153" causality="output" variability="continuous" initial="calculated" description="Largest |y_d,k - y_k| over the internal samples k = 0..K (true state)"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="max_abs_ez" valueReference="154" causality="output" variability="continuous" initial="calculated" description="Largest |z_d,k - z_k| over the internal samples k = 0..K (true state)"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="min_z" valueReference="155" causality="output" variability="continuous" initial="calculated" description="Smallest height z_k over the internal samples k = 0..K (true state)"><Real unit="m"/></ScalarVariable>
    <!-- inputs: the host's wind, held constant over a communication step -->
    <ScalarVariable name="wind_x" valueReference="156" causality="input" variability="continuous" description="Wind along world x from the host, held over a communication step and added to the internal wind model; acts through the translational drag"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="wind_y" valueReference="157" causality="input" variability="continuous" description="Wind along world y from the host, held over a communication step and added to the internal wind model; acts through the translational drag"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="wind_z" valueReference="158" causality="input" variability="continuous" description="Wind along world z from the host, held over a communication step and added to the internal wind model; acts through the translational drag"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- plant options of issue 14 (docs/plant-options.md); every default keeps the paper loop above, bit for bit -->
    <ScalarVariable name="dynamics" valueReference="159" causality="parameter" variability="fixed" initial="exact" description="Equations of motion of the true plant: 1 paper (the Euler-angle-rate model, the default), 2 rigid_body (Newton-Euler with body rates and a quaternion; docs/plant-options.md section 1)"><Enumeration declaredType="Dynamics" start="1"/></ScalarVariable>
    <ScalarVariable name="actuation" valueReference="160" causality="parameter" variability="fixed" initial="exact" description="What drives the true plant: 1 direct (U1..U4, the default), 2 rotors (the rotor speed commands w1..w4 of the mixer through the motor model; docs/plant-options.md section 2)"><Enumeration declaredType="Actuation" start="1"/></ScalarVariable>
    <ScalarVariable name="vehicle" valueReference="161" causality="parameter" variability="fixed" initial="exact" description="Airframe: 1 paper (the true plant is the explicit m, l, Ix, Iy, Iz, d, rotor and drag parameters; the default), 2 px4_sih_1kg, 3 crazyflie2 (the true plant is the preset's airframe and those explicit parameters are ignored; the controller's nominal ctrl_m, ctrl_l, ctrl_Ix, ctrl_Iy, ctrl_Iz, ctrl_d are then the preset's values too, so a preset flies without model error; g, ctrl_g and max_step are always the parameters'; docs/plant-options.md sections 8 and 12)"><Enumeration declaredType="Vehicle" start="1"/></ScalarVariable>
    <ScalarVariable name="ground" valueReference="162" causality="parameter" variability="fixed" initial="exact" description="A floor at z = 0: after each RK4 sub-step with z &lt;= 0, z is set to 0 and a downward z_dot to 0 (no bounce, no friction; docs/plant-options.md section 6)"><Boolean start="false"/></ScalarVariable>
    <!-- rotor model (actuation = rotors); the defaults are the paper preset's rotor model, which is not from the paper (docs/plant-options.md section 8) -->
    <ScalarVariable name="rotor1_x" valueReference="163" causality="parameter" variability="fixed" initial="exact" description="Rotor 1 position along the body x axis (FLU; default: the paper plus layout of arm l = 0.21 m) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor1_y" valueReference="164" causality="parameter" variability="fixed" initial="exact" description="Rotor 1 position along the body y axis (FLU) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0.21"/></ScalarVariable>
    <ScalarVariable name="rotor1_dir" valueReference="165" causality="parameter" variability="fixed" initial="exact" description="Rotor 1 spin: +1 counter-clockwise seen from above, -1 clockwise (ignored when vehicle is 2 or 3: the preset's value is used)"><Integer start="1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="rotor2_x" valueReference="166" causality="parameter" variability="fixed" initial="exact" description="Rotor 2 position along the body x axis (FLU; default: the paper plus layout of arm l = 0.21 m) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="-0.21"/></ScalarVariable>
    <ScalarVariable name="rotor2_y" valueReference="167" causality="parameter" variability="fixed" initial="exact" description="Rotor 2 position along the body y axis (FLU) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor2_dir" valueReference="168" causality="parameter" variability="fixed" initial="exact" description="Rotor 2 spin: +1 counter-clockwise seen from above, -1 clockwise (ignored when vehicle is 2 or 3: the preset's value is used)"><Integer start="-1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="rotor3_x" valueReference="169" causality="parameter" variability="fixed" initial="exact" description="Rotor 3 position along the body x axis (FLU; default: the paper plus layout of arm l = 0.21 m) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor3_y" valueReference="170" causality="parameter" variability="fixed" initial="exact" description="Rotor 3 position along the body y axis (FLU) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="-0.21"/></ScalarVariable>
    <ScalarVariable name="rotor3_dir" valueReference="171" causality="parameter" variability="fixed" initial="exact" description="Rotor 3 spin: +1 counter-clockwise seen from above, -1 clockwise (ignored when vehicle is 2 or 3: the preset's value is used)"><Integer start="1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="rotor4_x" valueReference="172" causality="parameter" variability="fixed" initial="exact" description="Rotor 4 position along the body x axis (FLU; default: the paper plus layout of arm l = 0.21 m) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0.21"/></ScalarVariable>
    <ScalarVariable name="rotor4_y" valueReference="173" causality="parameter" variability="fixed" initial="exact" description="Rotor 4 position along the body y axis (FLU) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor4_dir" valueReference="174" causality="parameter" variability="fixed" initial="exact" description="Rotor 4 spin: +1 counter-clockwise seen from above, -1 clockwise (ignored when vehicle is 2 or 3: the preset's value is used)"><Integer start="-1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="k_thrust" valueReference="175" causality="parameter" variability="fixed" initial="exact" description="Rotor thrust coefficient: T = k_thrust w^2 (the default is not from the paper, which gives no rotor constants) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s2/rad2" start="1e-05" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="k_torque" valueReference="176" causality="parameter" variability="fixed" initial="exact" description="Rotor drag-torque coefficient: torque = k_torque w^2 (default d k_thrust, so that the yaw torque is d U4) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.m.s2/rad2" start="1e-05" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="tau_motor" valueReference="177" causality="parameter" variability="fixed" initial="exact" description="Motor time constant of the first-order lag from the command to the rotor speed; 0: no lag (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="w_min" valueReference="178" causality="parameter" variability="fixed" initial="exact" description="Smallest rotor speed: commands are clamped to [w_min, w_max], and the mixer plans within them (w_min &lt; w_max) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="rad/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="w_max" valueReference="179" causality="parameter" variability="fixed" initial="exact" description="Largest rotor speed (w_min &lt; w_max) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="rad/s" start="10000" min="5e-324"/></ScalarVariable>
    <!-- drag against the air-relative velocity, body axes (docs/plant-options.md section 3) -->
    <ScalarVariable name="drag_lin_x" valueReference="180" causality="parameter" variability="fixed" initial="exact" description="Linear drag coefficient along the body x axis (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s/m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_lin_y" valueReference="181" causality="parameter" variability="fixed" initial="exact" description="Linear drag coefficient along the body y axis (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s/m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_lin_z" valueReference="182" causality="parameter" variability="fixed" initial="exact" description="Linear drag coefficient along the body z axis (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s/m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_quad_x" valueReference="183" causality="parameter" variability="fixed" initial="exact" description="Quadratic drag coefficient along the body x axis (force = -|v| drag_quad v per axis, v the air-relative velocity) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s2/m2" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_quad_y" valueReference="184" causality="parameter" variability="fixed" initial="exact" description="Quadratic drag coefficient along the body y axis (force = -|v| drag_quad v per axis, v the air-relative velocity) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s2/m2" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_quad_z" valueReference="185" causality="parameter" variability="fixed" initial="exact" description="Quadratic drag coefficient along the body z axis (force = -|v| drag_quad v per axis, v the air-relative velocity) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s2/m2" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_ang_x" valueReference="186" causality="parameter" variability="fixed" initial="exact" description="Rotational damping about the body x axis (torque = -drag_ang rate) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.m.s/rad" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_ang_y" valueReference="187" causality="parameter" variability="fixed" initial="exact" description="Rotational damping about the body y axis (torque = -drag_ang rate) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.m.s/rad" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_ang_z" valueReference="188" causality="parameter" variability="fixed" initial="exact" description="Rotational damping about the body z axis (torque = -drag_ang rate) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.m.s/rad" start="0" min="0"/></ScalarVariable>
    <!-- internal wind model, world frame (docs/plant-options.md section 4) -->
    <ScalarVariable name="wind_mean_x" valueReference="189" causality="parameter" variability="fixed" initial="exact" description="Mean wind along world x"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="wind_mean_y" valueReference="190" causality="parameter" variability="fixed" initial="exact" description="Mean wind along world y"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="wind_mean_z" valueReference="191" causality="parameter" variability="fixed" initial="exact" description="Mean wind along world z"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="gust_start" valueReference="192" causality="parameter" variability="fixed" initial="exact" description="Start time of the 1 - cosine gust"><Real unit="s" start="0"/></ScalarVariable>
    <ScalarVariable name="gust_duration" valueReference="193" causality="parameter" variability="fixed" initial="exact" description="Duration of the gust (must be &gt; 0 when a gust amplitude is not 0)"><Real unit="s" start="1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="gust_amp_x" valueReference="194" causality="parameter" variability="fixed" initial="exact" description="Peak gust velocity along world x, reached at gust_start + gust_duration/2 (0: no gust)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="gust_amp_y" valueReference="195" causality="parameter" variability="fixed" initial="exact" description="Peak gust velocity along world y, reached at gust_start + gust_duration/2 (0: no gust)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="gust_amp_z" valueReference="196" causality="parameter" variability="fixed" initial="exact" description="Peak gust velocity along world z, reached at gust_start + gust_duration/2 (0: no gust)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="turb_sigma_u" valueReference="197" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence intensity of component u (u along the horizontal mean wind, or world x without one; v to its left; w up); all three 0: no turbulence"><Real unit="m/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="turb_sigma_v" valueReference="198" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence intensity of component v (u along the horizontal mean wind, or world x without one; v to its left; w up); all three 0: no turbulence"><Real unit="m/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="turb_sigma_w" valueReference="199" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence intensity of component w (u along the horizontal mean wind, or world x without one; v to its left; w up); all three 0: no turbulence"><Real unit="m/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="turb_length_u" valueReference="200" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence length scale of component u"><Real unit="m" start="100" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_length_v" valueReference="201" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence length scale of component v"><Real unit="m" start="100" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_length_w" valueReference="202" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence length scale of component w"><Real unit="m" start="100" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_airspeed" valueReference="203" causality="parameter" variability="fixed" initial="exact" description="Speed at which the frozen turbulence field passes the vehicle (for a hovering vehicle: the mean wind speed)"><Real unit="m/s" start="5" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_sample" valueReference="204" causality="parameter" variability="fixed" initial="exact" description="Sample step of the turbulence, held in between"><Real unit="s" start="0.01" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_form" valueReference="205" causality="parameter" variability="fixed" initial="exact" description="Shaping filters: 1 mil_f_8785c (first order for u, second order for v and w), 2 first_order (first order for all three)"><Enumeration declaredType="TurbulenceForm" start="1"/></ScalarVariable>
    <ScalarVariable name="turb_seed" valueReference="206" causality="parameter" variability="fixed" initial="exact" description="Seed of the turbulence generator (as an unsigned 64-bit seed: the value's 32-bit two's-complement pattern, so -1 is 4294967295)"><Integer start="1"/></ScalarVariable>
    <!-- sensors: the controller reads truth + noise, delayed (docs/plant-options.md section 5); x .. psi_dot stay the true state -->
    <ScalarVariable name="noise_pos" valueReference="207" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the position (x, y, z) noise of the measurement the controller reads"><Real unit="m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="noise_angle" valueReference="208" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the angle (phi, theta, psi) noise of the measurement the controller reads"><Real unit="rad" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="noise_vel" valueReference="209" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the velocity (x_dot, y_dot, z_dot) noise of the measurement the controller reads"><Real unit="m/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="noise_rate" valueReference="210" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the rate (phi_dot, theta_dot, psi_dot, p, q, r) noise of the measurement the controller reads"><Real unit="rad/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="sensor_delay" valueReference="211" causality="parameter" variability="fixed" initial="exact" description="Delay of the measurement the controller reads, in control periods (one sensor sample per control period)"><Integer start="0" min="0" max="100"/></ScalarVariable>
    <ScalarVariable name="sensor_seed" valueReference="212" causality="parameter" variability="fixed" initial="exact" description="Seed of the sensor noise generator (as an unsigned 64-bit seed: the value's 32-bit two's-complement pattern, so -1 is 4294967295)"><Integer start="1"/></ScalarVariable>
    <!-- issue 15: the controller options beyond the paper (docs/equations.md section 8), all fixed; with the defaults (profile = paper) every option is off and the controller is the paper's bit for bit -->
    <ScalarVariable name="profile" valueReference="213" causality="parameter" variability="fixed" initial="exact" description="Defaults of the controller options and gains: 1 paper (the default: the paper law, Table 2 gains, every option off), 2 deployable (every option on, gains and limits of docs/equations.md section 8.10 scaled by the nominal mass and inertia); any parameter of the controller the host sets (since instantiation or reset) keeps its own value under either profile"><Enumeration declaredType="Profile" start="1"/></ScalarVariable>
    <ScalarVariable name="thrust_min" valueReference="214" causality="parameter" variability="fixed" initial="exact" description="Lower limit on the thrust U1 (docs/equations.md section 8.5); 0 = no lower limit (to limit at 0 itself set a tiny value such as 1e-9). Under profile = deployable, unless the host sets it: 0.2 m g"><Real unit="N" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="thrust_max" valueReference="215" causality="parameter" variability="fixed" initial="exact" description="Upper limit on the thrust U1 (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 1.8 m g"><Real unit="N" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="tilt_max" valueReference="216" causality="parameter" variability="fixed" initial="exact" description="Limit on the commanded roll and pitch, each (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 0.5 rad"><Real unit="rad" start="0" min="0" max="1.5707963267948966"/></ScalarVariable>
    <ScalarVariable name="torque_max_x" valueReference="217" causality="parameter" variability="fixed" initial="exact" description="Limit on |l U2| (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 20 rad/s2 times Ix"><Real unit="N.m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="torque_max_y" valueReference="218" causality="parameter" variability="fixed" initial="exact" description="Limit on |l U3| (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 20 rad/s2 times Iy"><Real unit="N.m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="torque_max_z" valueReference="219" causality="parameter" variability="fixed" initial="exact" description="Limit on |d U4| (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 3 rad/s2 times Iz"><Real unit="N.m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="anti_windup" valueReference="220" causality="parameter" variability="fixed" initial="exact" description="Freeze the tuning and the integrators of a channel while its output is limited (section 8.6). Under profile = deployable, unless the host sets it: true"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="k_iz" valueReference="221" causality="parameter" variability="fixed" initial="exact" description="Integral gain on the altitude error, s_z = c_z e_z + e_z_dot + k_iz int(e_z) (section 8.4); 0 = off. Under profile = deployable, unless the host sets it: 4"><Real unit="1/s2" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="k_ixy" valueReference="222" causality="parameter" variability="fixed" initial="exact" description="Integral gain on the x/y errors, position terms on e + k_ixy int(e) (section 8.4); 0 = off. Under profile = deployable, unless the host sets it: 1"><Real unit="1/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="per_second_tuning" valueReference="223" causality="parameter" variability="fixed" initial="exact" description="Take the tuning learning rates and momentum per second (alpha_z0_per_s .. momentum_tau) at the sample period T instead of alpha_z0, alpha_psi0, k_inc, k_dec, eta per sample (section 8.7). Under profile = deployable, unless the host sets it: true"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="alpha_z0_per_s" valueReference="224" causality="parameter" variability="fixed" initial="exact" description="Base learning rate of the z channel per second, alpha_z0 = alpha_z0_per_s T with per_second_tuning (section 8.7; default the paper's 0.01 at 1 ms)"><Real unit="1/s" start="10" min="0"/></ScalarVariable>
    <ScalarVariable name="alpha_psi0_per_s" valueReference="225" causality="parameter" variability="fixed" initial="exact" description="Base learning rate of the yaw channel per second, alpha_psi0 = alpha_psi0_per_s T with per_second_tuning (section 8.7; default the paper's 0.1 at 1 ms)"><Real unit="1/s" start="100" min="0"/></ScalarVariable>
    <ScalarVariable name="inc_per_s" valueReference="226" causality="parameter" variability="fixed" initial="exact" description="Learning-rate increase per second, k_inc = exp(inc_per_s T) with per_second_tuning (section 8.7; default ln(1.1)/1 ms)"><Real unit="1/s" start="95.31017980432493" min="0"/></ScalarVariable>
    <ScalarVariable name="dec_per_s" valueReference="227" causality="parameter" variability="fixed" initial="exact" description="Learning-rate decrease per second, k_dec = exp(dec_per_s T) with per_second_tuning (section 8.7; default ln(0.9)/1 ms)"><Real unit="1/s" start="-105.36051565782628" max="0"/></ScalarVariable>
    <ScalarVariable name="momentum_tau" valueReference="228" causality="parameter" variability="fixed" initial="exact" description="Momentum time constant, eta = exp(-T/momentum_tau) with per_second_tuning (section 8.7; 0 = no momentum; default 1 ms/ln 2, the paper's eta = 0.5 at 1 ms)"><Real unit="s" start="0.0014426950408889636" min="0"/></ScalarVariable>
    <ScalarVariable name="any_heading" valueReference="229" causality="parameter" variability="fixed" initial="exact" description="The x/y channels in the yaw frame, valid at every heading (section 8.3). Under profile = deployable, unless the host sets it: true"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="wrap_yaw_error" valueReference="230" causality="parameter" variability="fixed" initial="exact" description="Take the yaw error on the circle, in (-pi, pi] (section 8.2). Under profile = deployable, unless the host sets it: true"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="rate_filter_tau" valueReference="231" causality="parameter" variability="fixed" initial="exact" description="Time constant of a first-order low-pass on the measured angular rates (section 8.1); 0 = off. Under profile = deployable, unless the host sets it: 0.005 s"><Real unit="s" start="0" min="0"/></ScalarVariable>
    <!-- issue 15: health of the controller (Reals, 0/1 and fractions), saved with the FMU state -->
    <ScalarVariable name="thrust_limited" valueReference="232" causality="output" variability="discrete" initial="calculated" description="1 when the thrust U1 of this sample was limited (thrust_min, thrust_max), else 0 (docs/equations.md section 8.9)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="tilt_limited" valueReference="233" causality="output" variability="discrete" initial="calculated" description="1 when a commanded roll or pitch of this sample was limited (tilt_max), else 0"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="tuning_frozen" valueReference="234" causality="output" variability="discrete" initial="calculated" description="1 when the anti-windup froze a tuning channel at this sample, else 0"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="thrust_limited_fraction" valueReference="235" causality="output" variability="discrete" initial="calculated" description="Fraction of the samples k = 0..K (this one included) with thrust_limited = 1"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="tilt_limited_fraction" valueReference="236" causality="output" variability="discrete" initial="calculated" description="Fraction of the samples k = 0..K (this one included) with tilt_limited = 1"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="tuning_frozen_fraction" valueReference="237" causality="output" variability="discrete" initial="calculated" description="Fraction of the samples k = 0..K (this one included) with tuning_frozen = 1"><Real unit="1"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown name="x" dependencies=""/>
      <Unknown name="y" dependencies=""/>
      <Unknown name="z" dependencies=""/>
      <Unknown name="phi" dependencies=""/>
      <Unknown name="theta" dependencies=""/>
      <Unknown name="psi" dependencies=""/>
      <Unknown name="x_dot" dependencies=""/>
      <Unknown name="y_dot" dependencies=""/>
      <Unknown name="z_dot" dependencies=""/>
      <Unknown name="phi_dot" dependencies=""/>
      <Unknown name="theta_dot" dependencies=""/>
      <Unknown name="psi_dot" dependencies=""/>
      <Unknown name="x_d" dependencies=""/>
      <Unknown name="y_d" dependencies=""/>
      <Unknown name="z_d" dependencies=""/>
      <Unknown name="psi_d" dependencies=""/>
      <Unknown name="U1" dependencies=""/>
      <Unknown name="U2" dependencies=""/>
      <Unknown name="U3" dependencies=""/>
      <Unknown name="U4" dependencies=""/>
      <Unknown name="s_z" dependencies=""/>
      <Unknown name="s_phi" dependencies=""/>
      <Unknown name="s_theta" dependencies=""/>
      <Unknown name="s_psi" dependencies=""/>
      <Unknown name="c_z" dependencies=""/>
      <Unknown name="eps_z" dependencies=""/>
      <Unknown name="c_psi" dependencies=""/>
      <Unknown name="eps_psi" dependencies=""/>
      <Unknown name="alpha_z" dependencies=""/>
      <Unknown name="alpha_psi" dependencies=""/>
      <Unknown name="phi_d" dependencies=""/>
      <Unknown name="theta_d" dependencies=""/>
      <Unknown name="ise_x" dependencies=""/>
      <Unknown name="ise_y" dependencies=""/>
      <Unknown name="ise_z" dependencies=""/>
      <Unknown name="tv_U1" dependencies=""/>
      <Unknown name="tv_U2" dependencies=""/>
      <Unknown name="tv_U3" dependencies=""/>
      <Unknown name="tv_U4" dependencies=""/>
      <Unknown name="n_samples" dependencies=""/>
      <Unknown name="p" dependencies=""/>
      <Unknown name="q" dependencies=""/>
      <Unknown name="r" dependencies=""/>
      <Unknown name="q0" dependencies=""/>
      <Unknown name="q1" dependencies=""/>
      <Unknown name="q2" dependencies=""/>
      <Unknown name="q3" dependencies=""/>
      <Unknown name="rotor1_speed" dependencies=""/>
      <Unknown name="rotor2_speed" dependencies=""/>
      <Unknown name="rotor3_speed" dependencies=""/>
      <Unknown name="rotor4_speed" dependencies=""/>
      <Unknown name="w1" dependencies=""/>
      <Unknown name="w2" dependencies=""/>
      <Unknown name="w3" dependencies=""/>
      <Unknown name="w4" dependencies=""/>
      <Unknown name="rotors_saturated" dependencies=""/>
      <Unknown name="sat_fraction" dependencies=""/>
      <Unknown name="max_abs_ex" dependencies=""/>
      <Unknown name="max_abs_ey" dependencies=""/>
      <Unknown name="max_abs_ez" dependencies=""/>
      <Unknown name="min_z" dependencies=""/>
      <Unknown name="thrust_limited" dependencies=""/>
      <Unknown name="tilt_limited" dependencies=""/>
      <Unknown name="tuning_frozen" dependencies=""/>
      <Unknown name="thrust_limited_fraction" dependencies=""/>
      <Unknown name="tilt_limited_fraction" dependencies=""/>
      <Unknown name="tuning_frozen_fraction" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
