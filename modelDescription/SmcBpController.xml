<?xml version="1.0" encoding="UTF-8"?>
<!--
  Source of the SmcBpController modelDescription. build.rs reads this file, checks it, derives the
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
  modelName="SmcBpController"
  guid="@GUID@"
  description="Four-channel sliding mode controller with online improved-BP tuning of the height/yaw manifold parameters and decoupled desired roll/pitch ('Improved BP network based sliding model tracking control for a quadrotor UAV'); also the 2-SMC and standard-BP baselines"
  generationTool="quadrotor-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="SmcBpController"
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
    <Unit name="m/s3"><BaseUnit m="1" s="-3"/></Unit>
    <Unit name="m/s4"><BaseUnit m="1" s="-4"/></Unit>
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="rad/s2"><BaseUnit rad="1" s="-2"/></Unit>
    <Unit name="rad/s3"><BaseUnit rad="1" s="-3"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m"><BaseUnit kg="1" m="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="1/s"><BaseUnit s="-1"/></Unit>
    <Unit name="N.m"><BaseUnit kg="1" m="2" s="-2"/></Unit>
    <Unit name="N.s2/rad2"><BaseUnit kg="1" m="1" rad="-2"/></Unit>
    <Unit name="N.m.s2/rad2"><BaseUnit kg="1" m="2" rad="-2"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="1/s2"><BaseUnit s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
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
    <SimpleType name="Frame">
      <Enumeration>
        <Item name="z_up" value="1" description="The paper's: world z up, body x forward, y left, z up (FLU), ZYX Euler angles"/>
        <Item name="ned" value="2" description="World north-east-down, body front-right-down (FRD), ZYX Euler angles"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="RateInput">
      <Enumeration>
        <Item name="euler_rates" value="1" description="The plant reports Euler-angle rates phi_dot, theta_dot, psi_dot (the paper's state)"/>
        <Item name="body_rates" value="2" description="The plant reports body rates p, q, r in the body frame of frame"/>
      </Enumeration>
    </SimpleType>
  </TypeDefinitions>

  <LogCategories>
    <Category name="logStatusError" description="Errors: rejected calls and values, failed steps"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logAll" description="Every call (debug logging)"/>
  </LogCategories>

  <DefaultExperiment startTime="0" stopTime="60" stepSize="0.001"/>

  <VendorAnnotations>
    <Tool name="fmi2-codegen">
      <Groups>
        <Group name="state" type="State" description="The plant state X: position x, y, z (inertial frame), Euler angles phi, theta, psi, then their rates (docs/equations.md section 1)" variables="x y z phi theta psi x_dot y_dot z_dot phi_dot theta_dot psi_dot"/>
        <Group name="reference" type="Reference" description="The reference trajectory: x_d, y_d, z_d with four derivatives each, then psi_d with two (docs/equations.md section 2)" variables="x_d x_d_dot x_d_ddot x_d_dddot x_d_ddddot y_d y_d_dot y_d_ddot y_d_dddot y_d_ddddot z_d z_d_dot z_d_ddot z_d_dddot z_d_ddddot psi_d psi_d_dot psi_d_ddot"/>
        <Group name="gains" type="ControllerGainReals" description="The controller gains shared by SmcBpController and QuadrotorClosedLoop: Table 2 (beta, eps, c3 c4 c7 c8, k_pos k_vel), the start gains, the tuning constants and bounds, the thrust floor (docs/equations.md sections 3 to 5)" variables="beta_z beta_psi beta_phi beta_theta eps_phi eps_theta c3 c4 c7 c8 k_pos k_vel c_z0 eps_z0 c_psi0 eps_psi0 alpha_z0 alpha_psi0 k_inc k_dec alpha_max eta c_min c_max eps_min eps_max thrust_floor"/>
      </Groups>
    </Tool>
  </VendorAnnotations>

  <ModelVariables>

    <ScalarVariable name="x" valueReference="0" causality="input" variability="continuous" description="Measured position x (plant output)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="1" causality="input" variability="continuous" description="Measured position y (plant output)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="z" valueReference="2" causality="input" variability="continuous" description="Measured height z (plant output)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="phi" valueReference="3" causality="input" variability="continuous" description="Measured roll angle (plant output)"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="theta" valueReference="4" causality="input" variability="continuous" description="Measured pitch angle (plant output)"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="psi" valueReference="5" causality="input" variability="continuous" description="Measured yaw angle (plant output)"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="x_dot" valueReference="6" causality="input" variability="continuous" description="Measured velocity dx/dt (plant output)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="y_dot" valueReference="7" causality="input" variability="continuous" description="Measured velocity dy/dt (plant output)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="z_dot" valueReference="8" causality="input" variability="continuous" description="Measured velocity dz/dt (plant output)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="phi_dot" valueReference="9" causality="input" variability="continuous" description="Measured roll rate (Euler-angle rate) (plant output)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="theta_dot" valueReference="10" causality="input" variability="continuous" description="Measured pitch rate (Euler-angle rate) (plant output)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="psi_dot" valueReference="11" causality="input" variability="continuous" description="Measured yaw rate (Euler-angle rate) (plant output)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="x_d" valueReference="12" causality="input" variability="continuous" description="Desired x position (trajectory output)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="x_d_dot" valueReference="13" causality="input" variability="continuous" description="Desired x velocity (derivative 1) (trajectory output)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="x_d_ddot" valueReference="14" causality="input" variability="continuous" description="Desired x acceleration (derivative 2) (trajectory output)"><Real unit="m/s2" start="0"/></ScalarVariable>
    <ScalarVariable name="x_d_dddot" valueReference="15" causality="input" variability="continuous" description="Desired x jerk (derivative 3) (trajectory output)"><Real unit="m/s3" start="0"/></ScalarVariable>
    <ScalarVariable name="x_d_ddddot" valueReference="16" causality="input" variability="continuous" description="Desired x snap (derivative 4) (trajectory output)"><Real unit="m/s4" start="0"/></ScalarVariable>
    <ScalarVariable name="y_d" valueReference="17" causality="input" variability="continuous" description="Desired y position (trajectory output)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="y_d_dot" valueReference="18" causality="input" variability="continuous" description="Desired y velocity (derivative 1) (trajectory output)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="y_d_ddot" valueReference="19" causality="input" variability="continuous" description="Desired y acceleration (derivative 2) (trajectory output)"><Real unit="m/s2" start="0"/></ScalarVariable>
    <ScalarVariable name="y_d_dddot" valueReference="20" causality="input" variability="continuous" description="Desired y jerk (derivative 3) (trajectory output)"><Real unit="m/s3" start="0"/></ScalarVariable>
    <ScalarVariable name="y_d_ddddot" valueReference="21" causality="input" variability="continuous" description="Desired y snap (derivative 4) (trajectory output)"><Real unit="m/s4" start="0"/></ScalarVariable>
    <ScalarVariable name="z_d" valueReference="22" causality="input" variability="continuous" description="Desired z position (trajectory output)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="z_d_dot" valueReference="23" causality="input" variability="continuous" description="Desired z velocity (derivative 1) (trajectory output)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="z_d_ddot" valueReference="24" causality="input" variability="continuous" description="Desired z acceleration (derivative 2) (trajectory output)"><Real unit="m/s2" start="0"/></ScalarVariable>
    <ScalarVariable name="z_d_dddot" valueReference="25" causality="input" variability="continuous" description="Desired z jerk (derivative 3) (trajectory output)"><Real unit="m/s3" start="0"/></ScalarVariable>
    <ScalarVariable name="z_d_ddddot" valueReference="26" causality="input" variability="continuous" description="Desired z snap (derivative 4) (trajectory output)"><Real unit="m/s4" start="0"/></ScalarVariable>
    <ScalarVariable name="psi_d" valueReference="27" causality="input" variability="continuous" description="Desired yaw angle (trajectory output)"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="psi_d_dot" valueReference="28" causality="input" variability="continuous" description="Desired yaw derivative 1 (trajectory output)"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="psi_d_ddot" valueReference="29" causality="input" variability="continuous" description="Desired yaw derivative 2 (trajectory output)"><Real unit="rad/s2" start="0"/></ScalarVariable>
    <ScalarVariable name="U1" valueReference="30" causality="output" variability="continuous" initial="calculated" description="Total thrust U1 (Eq 11)"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="U2" valueReference="31" causality="output" variability="continuous" initial="calculated" description="Roll input U2 (Eq 11, corrected)"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="U3" valueReference="32" causality="output" variability="continuous" initial="calculated" description="Pitch input U3 (Eq 11, corrected)"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="U4" valueReference="33" causality="output" variability="continuous" initial="calculated" description="Yaw input U4 (Eq 11)"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="s_z" valueReference="34" causality="output" variability="continuous" initial="calculated" description="Height sliding variable s_z = c_z e_z + de_z (Eq 8)"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="s_phi" valueReference="35" causality="output" variability="continuous" initial="calculated" description="Roll/y sliding variable s_phi (Eq 9)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="s_theta" valueReference="36" causality="output" variability="continuous" initial="calculated" description="Pitch/x sliding variable s_theta (Eq 9)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="s_psi" valueReference="37" causality="output" variability="continuous" initial="calculated" description="Yaw sliding variable s_psi (Eq 8)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="c_z" valueReference="38" causality="output" variability="continuous" initial="calculated" description="Height manifold coefficient c_z that produced the current U"><Real unit="1/s"/></ScalarVariable>
    <ScalarVariable name="eps_z" valueReference="39" causality="output" variability="continuous" initial="calculated" description="Height reaching gain eps_z that produced the current U"><Real unit="m/s2"/></ScalarVariable>
    <ScalarVariable name="c_psi" valueReference="40" causality="output" variability="continuous" initial="calculated" description="Yaw manifold coefficient c_psi that produced the current U"><Real unit="1/s"/></ScalarVariable>
    <ScalarVariable name="eps_psi" valueReference="41" causality="output" variability="continuous" initial="calculated" description="Yaw reaching gain eps_psi that produced the current U"><Real unit="rad/s2"/></ScalarVariable>
    <ScalarVariable name="alpha_z" valueReference="42" causality="output" variability="continuous" initial="calculated" description="Current learning rate of the height channel (Eq 18)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="alpha_psi" valueReference="43" causality="output" variability="continuous" initial="calculated" description="Current learning rate of the yaw channel (Eq 18)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="phi_d" valueReference="44" causality="output" variability="continuous" initial="calculated" description="Desired roll angle (Eq 6; 0 for 2-SMC and standard BP)"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="theta_d" valueReference="45" causality="output" variability="continuous" initial="calculated" description="Desired pitch angle (Eq 7; 0 for 2-SMC and standard BP)"><Real unit="rad"/></ScalarVariable>
    <!-- parameters: tunable (set while stepping, they act from the current sample on and the tuner keeps its adapted state; docs/simulink.md) are the nominal m, Ix, Iy, Iz, the Table 2 gains, the tuning constants and bounds and thrust_floor; fixed are method, l, g, d, the start values c_z0, eps_z0, c_psi0, eps_psi0 and the boundary (frame, rates, rotors) -->
    <ScalarVariable name="method" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="Control method: 1 two_smc (fixed gains, zero desired roll/pitch), 2 standard_bp (Eq 15 tuning, zero desired roll/pitch), 3 improved_bp (the paper's method), 4 se3 (not part of the paper: the geometric SE(3) tracking controller of Lee, Leok and McClamroch 2010, gains from the nominal model, docs/equations.md section 8.8)"><Enumeration declaredType="Method" start="3"/></ScalarVariable>
    <ScalarVariable name="m" valueReference="47" causality="parameter" variability="tunable" initial="exact" description="Nominal mass used by the control law"><Real unit="kg" start="1.1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="l" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Nominal arm length"><Real unit="m" start="0.21" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="Ix" valueReference="49" causality="parameter" variability="tunable" initial="exact" description="Nominal moment of inertia about x"><Real unit="kg.m2" start="1.22" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="Iy" valueReference="50" causality="parameter" variability="tunable" initial="exact" description="Nominal moment of inertia about y"><Real unit="kg.m2" start="1.22" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="Iz" valueReference="51" causality="parameter" variability="tunable" initial="exact" description="Nominal moment of inertia about z"><Real unit="kg.m2" start="2.2" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="g" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Nominal gravitational acceleration"><Real unit="m/s2" start="9.8" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="d" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Nominal yaw-moment coefficient"><Real unit="m" start="1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="beta_z" valueReference="54" causality="parameter" variability="tunable" initial="exact" description="Height reaching-law gain beta_z (Table 2)"><Real unit="1/s" start="0.3" min="0"/></ScalarVariable>
    <ScalarVariable name="beta_psi" valueReference="55" causality="parameter" variability="tunable" initial="exact" description="Yaw reaching-law gain beta_psi (Table 2)"><Real unit="1/s" start="2" min="0"/></ScalarVariable>
    <ScalarVariable name="beta_phi" valueReference="56" causality="parameter" variability="tunable" initial="exact" description="Roll reaching-law gain beta_phi (Table 2)"><Real unit="1/s" start="5" min="0"/></ScalarVariable>
    <ScalarVariable name="beta_theta" valueReference="57" causality="parameter" variability="tunable" initial="exact" description="Pitch reaching-law gain beta_theta (Table 2)"><Real unit="1/s" start="5" min="0"/></ScalarVariable>
    <ScalarVariable name="eps_phi" valueReference="58" causality="parameter" variability="tunable" initial="exact" description="Roll reaching-law gain eps_phi (Table 2)"><Real unit="rad/s2" start="0.5" min="0"/></ScalarVariable>
    <ScalarVariable name="eps_theta" valueReference="59" causality="parameter" variability="tunable" initial="exact" description="Pitch reaching-law gain eps_theta (Table 2)"><Real unit="rad/s2" start="0.5" min="0"/></ScalarVariable>
    <ScalarVariable name="c3" valueReference="60" causality="parameter" variability="tunable" initial="exact" description="Roll manifold coefficient c3 (Eq 10, Table 2)"><Real unit="1/s" start="6"/></ScalarVariable>
    <ScalarVariable name="c4" valueReference="61" causality="parameter" variability="tunable" initial="exact" description="Roll manifold coefficient c4 (Eq 10, Table 2)"><Real unit="1" start="1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="c7" valueReference="62" causality="parameter" variability="tunable" initial="exact" description="Pitch manifold coefficient c7 (Eq 10, Table 2)"><Real unit="1/s" start="6"/></ScalarVariable>
    <ScalarVariable name="c8" valueReference="63" causality="parameter" variability="tunable" initial="exact" description="Pitch manifold coefficient c8 (Eq 10, Table 2)"><Real unit="1" start="1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="k_pos" valueReference="64" causality="parameter" variability="tunable" initial="exact" description="Numerator of c1 = -k_pos m/(T cos psi) and c5 = k_pos m/(T cos phi cos psi) (Eq 10)"><Real unit="rad/s3" start="6"/></ScalarVariable>
    <ScalarVariable name="k_vel" valueReference="65" causality="parameter" variability="tunable" initial="exact" description="Numerator of c2 = -k_vel m/(T cos psi) and c6 = k_vel m/(T cos phi cos psi) (Eq 10)"><Real unit="rad/s2" start="11"/></ScalarVariable>
    <ScalarVariable name="c_z0" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="Start value c_z,0 of the height manifold coefficient (Table 2)"><Real unit="1/s" start="0.1"/></ScalarVariable>
    <ScalarVariable name="eps_z0" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="Start value eps_z,0 (Table 2)"><Real unit="m/s2" start="0.1"/></ScalarVariable>
    <ScalarVariable name="c_psi0" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="Start value c_psi,0 of the yaw manifold coefficient (Table 2)"><Real unit="1/s" start="0.1"/></ScalarVariable>
    <ScalarVariable name="eps_psi0" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="Start value eps_psi,0 (Table 2)"><Real unit="rad/s2" start="0.1"/></ScalarVariable>
    <ScalarVariable name="alpha_z0" valueReference="70" causality="parameter" variability="tunable" initial="exact" description="Base learning rate alpha_z,0 of the height channel (Table 2)"><Real unit="1" start="0.01" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="alpha_psi0" valueReference="71" causality="parameter" variability="tunable" initial="exact" description="Base learning rate alpha_psi,0 of the yaw channel (Table 2)"><Real unit="1" start="0.1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="k_inc" valueReference="72" causality="parameter" variability="tunable" initial="exact" description="Learning-rate increase factor k_inc (Eq 18)"><Real unit="1" start="1.1" min="1"/></ScalarVariable>
    <ScalarVariable name="k_dec" valueReference="73" causality="parameter" variability="tunable" initial="exact" description="Learning-rate decrease factor k_dec (Eq 18)"><Real unit="1" start="0.9" min="5e-324" max="0.9999999999999999"/></ScalarVariable>
    <ScalarVariable name="alpha_max" valueReference="74" causality="parameter" variability="tunable" initial="exact" description="Upper bound of the learning rate as a multiple of alpha0"><Real unit="1" start="10" min="1"/></ScalarVariable>
    <ScalarVariable name="eta" valueReference="75" causality="parameter" variability="tunable" initial="exact" description="Momentum factor eta (Eq 19-20)"><Real unit="1" start="0.5" min="0" max="0.9999999999999999"/></ScalarVariable>
    <ScalarVariable name="c_min" valueReference="76" causality="parameter" variability="tunable" initial="exact" description="Lower projection bound of c_z and c_psi"><Real unit="1/s" start="0.05" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="c_max" valueReference="77" causality="parameter" variability="tunable" initial="exact" description="Upper projection bound of c_z and c_psi"><Real unit="1/s" start="10"/></ScalarVariable>
    <ScalarVariable name="eps_min" valueReference="78" causality="parameter" variability="tunable" initial="exact" description="Lower projection bound of eps_z and eps_psi (in their own units)"><Real unit="1" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="eps_max" valueReference="79" causality="parameter" variability="tunable" initial="exact" description="Upper projection bound of eps_z and eps_psi (in their own units)"><Real unit="1" start="10"/></ScalarVariable>
    <ScalarVariable name="thrust_floor" valueReference="80" causality="parameter" variability="tunable" initial="exact" description="Floor of U1 in Eq 10's denominators, as a fraction of m g"><Real unit="1" start="0.5" min="5e-324" max="1"/></ScalarVariable>
    <!-- locals: what the tuning step uses of the sample the outputs hold (docs/equations.md section 5) -->
    <ScalarVariable name="e_z" valueReference="81" causality="local" variability="continuous" initial="calculated" description="Height tracking error e_z = z_d - z of the current sample"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="b_z" valueReference="82" causality="local" variability="continuous" initial="calculated" description="Height input gain b_z = m/(cos theta cos phi) of the current sample"><Real unit="kg"/></ScalarVariable>
    <ScalarVariable name="e_psi" valueReference="83" causality="local" variability="continuous" initial="calculated" description="Yaw tracking error e_psi = psi_d - psi of the current sample"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="b_psi" valueReference="84" causality="local" variability="continuous" initial="calculated" description="Yaw input gain b_psi = Iz/d"><Real unit="kg.m"/></ScalarVariable>
    <!-- a plant of another convention (docs/own-plant.md): frame, rates, torques and rotors -->
    <ScalarVariable name="frame" valueReference="85" causality="parameter" variability="fixed" initial="exact" description="Frame of every position, velocity, attitude, torque and rotor quantity at the boundary: 1 z_up (the paper), 2 ned (NED world, FRD body)"><Enumeration declaredType="Frame" start="1"/></ScalarVariable>
    <ScalarVariable name="rate_input" valueReference="86" causality="parameter" variability="fixed" initial="exact" description="Angular rates the plant reports: 1 euler_rates (inputs phi_dot theta_dot psi_dot), 2 body_rates (inputs p q r)"><Enumeration declaredType="RateInput" start="1"/></ScalarVariable>
    <ScalarVariable name="p" valueReference="87" causality="input" variability="continuous" description="Measured body rate about the body x axis (roll), in the body frame of frame; read only with rate_input = body_rates"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="88" causality="input" variability="continuous" description="Measured body rate about the body y axis (pitch), in the body frame of frame; read only with rate_input = body_rates"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="r" valueReference="89" causality="input" variability="continuous" description="Measured body rate about the body z axis (yaw), in the body frame of frame; read only with rate_input = body_rates"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor1_x" valueReference="90" causality="parameter" variability="fixed" initial="exact" description="Rotor 1 position along the body x axis of frame (default: the paper plus layout of arm l = 0.21 m)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor1_y" valueReference="91" causality="parameter" variability="fixed" initial="exact" description="Rotor 1 position along the body y axis of frame"><Real unit="m" start="0.21"/></ScalarVariable>
    <ScalarVariable name="rotor1_dir" valueReference="92" causality="parameter" variability="fixed" initial="exact" description="Rotor 1 spin: +1 counter-clockwise seen from above, -1 clockwise"><Integer start="1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="rotor2_x" valueReference="93" causality="parameter" variability="fixed" initial="exact" description="Rotor 2 position along the body x axis of frame (default: the paper plus layout of arm l = 0.21 m)"><Real unit="m" start="-0.21"/></ScalarVariable>
    <ScalarVariable name="rotor2_y" valueReference="94" causality="parameter" variability="fixed" initial="exact" description="Rotor 2 position along the body y axis of frame"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor2_dir" valueReference="95" causality="parameter" variability="fixed" initial="exact" description="Rotor 2 spin: +1 counter-clockwise seen from above, -1 clockwise"><Integer start="-1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="rotor3_x" valueReference="96" causality="parameter" variability="fixed" initial="exact" description="Rotor 3 position along the body x axis of frame (default: the paper plus layout of arm l = 0.21 m)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor3_y" valueReference="97" causality="parameter" variability="fixed" initial="exact" description="Rotor 3 position along the body y axis of frame"><Real unit="m" start="-0.21"/></ScalarVariable>
    <ScalarVariable name="rotor3_dir" valueReference="98" causality="parameter" variability="fixed" initial="exact" description="Rotor 3 spin: +1 counter-clockwise seen from above, -1 clockwise"><Integer start="1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="rotor4_x" valueReference="99" causality="parameter" variability="fixed" initial="exact" description="Rotor 4 position along the body x axis of frame (default: the paper plus layout of arm l = 0.21 m)"><Real unit="m" start="0.21"/></ScalarVariable>
    <ScalarVariable name="rotor4_y" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="Rotor 4 position along the body y axis of frame"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor4_dir" valueReference="101" causality="parameter" variability="fixed" initial="exact" description="Rotor 4 spin: +1 counter-clockwise seen from above, -1 clockwise"><Integer start="-1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="k_thrust" valueReference="102" causality="parameter" variability="fixed" initial="exact" description="Rotor thrust coefficient: T = k_thrust w^2 (the default is not from the paper, which gives no rotor constants)"><Real unit="N.s2/rad2" start="1e-05" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="k_torque" valueReference="103" causality="parameter" variability="fixed" initial="exact" description="Rotor drag-torque coefficient: torque = k_torque w^2 (default d k_thrust, so that the yaw torque is d U4)"><Real unit="N.m.s2/rad2" start="1e-05" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="rotor_thrust_min" valueReference="104" causality="parameter" variability="fixed" initial="exact" description="Smallest rotor thrust the mixer may command"><Real unit="N" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="rotor_thrust_max" valueReference="105" causality="parameter" variability="fixed" initial="exact" description="Largest rotor thrust the mixer may command"><Real unit="N" start="1000000" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="tau_x" valueReference="106" causality="output" variability="continuous" initial="calculated" description="Demanded body torque about the body x axis of frame (l U2, nominal l and d)"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="tau_y" valueReference="107" causality="output" variability="continuous" initial="calculated" description="Demanded body torque about the body y axis of frame (l U3, nominal l and d)"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="tau_z" valueReference="108" causality="output" variability="continuous" initial="calculated" description="Demanded body torque about the body z axis of frame (d U4, nominal l and d)"><Real unit="N.m"/></ScalarVariable>
    <ScalarVariable name="T1" valueReference="109" causality="output" variability="continuous" initial="calculated" description="Rotor 1 thrust from the mixer, within [rotor_thrust_min, rotor_thrust_max]"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="T2" valueReference="110" causality="output" variability="continuous" initial="calculated" description="Rotor 2 thrust from the mixer, within [rotor_thrust_min, rotor_thrust_max]"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="T3" valueReference="111" causality="output" variability="continuous" initial="calculated" description="Rotor 3 thrust from the mixer, within [rotor_thrust_min, rotor_thrust_max]"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="T4" valueReference="112" causality="output" variability="continuous" initial="calculated" description="Rotor 4 thrust from the mixer, within [rotor_thrust_min, rotor_thrust_max]"><Real unit="N"/></ScalarVariable>
    <ScalarVariable name="w1" valueReference="113" causality="output" variability="continuous" initial="calculated" description="Rotor 1 speed command sqrt(T1/k_thrust)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="w2" valueReference="114" causality="output" variability="continuous" initial="calculated" description="Rotor 2 speed command sqrt(T2/k_thrust)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="w3" valueReference="115" causality="output" variability="continuous" initial="calculated" description="Rotor 3 speed command sqrt(T3/k_thrust)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="w4" valueReference="116" causality="output" variability="continuous" initial="calculated" description="Rotor 4 speed command sqrt(T4/k_thrust)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="mixer_saturated" valueReference="117" causality="output" variability="continuous" initial="calculated" description="1 when the rotors could not give the demanded thrust and torques this sample (yaw given up first, then roll/pitch scaled), else 0"><Real unit="1"/></ScalarVariable>
    <!-- issue 15: the controller options beyond the paper (docs/equations.md section 8), all fixed; with the defaults (profile = paper) every option is off and the controller is the paper's bit for bit -->
    <ScalarVariable name="profile" valueReference="118" causality="parameter" variability="fixed" initial="exact" description="Defaults of the controller options and gains: 1 paper (the default: the paper law, Table 2 gains, every option off), 2 deployable (every option on, gains and limits of docs/equations.md section 8.10 scaled by the nominal mass and inertia); any parameter of the controller the host sets (since instantiation or reset) keeps its own value under either profile"><Enumeration declaredType="Profile" start="1"/></ScalarVariable>
    <ScalarVariable name="thrust_min" valueReference="119" causality="parameter" variability="fixed" initial="exact" description="Lower limit on the thrust U1 (docs/equations.md section 8.5); 0 = no lower limit (to limit at 0 itself set a tiny value such as 1e-9). Under profile = deployable, unless the host sets it: 0.2 m g"><Real unit="N" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="thrust_max" valueReference="120" causality="parameter" variability="fixed" initial="exact" description="Upper limit on the thrust U1 (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 1.8 m g"><Real unit="N" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="tilt_max" valueReference="121" causality="parameter" variability="fixed" initial="exact" description="Limit on the commanded roll and pitch, each (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 0.5 rad"><Real unit="rad" start="0" min="0" max="1.5707963267948966"/></ScalarVariable>
    <ScalarVariable name="torque_max_x" valueReference="122" causality="parameter" variability="fixed" initial="exact" description="Limit on |l U2| (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 20 rad/s2 times Ix"><Real unit="N.m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="torque_max_y" valueReference="123" causality="parameter" variability="fixed" initial="exact" description="Limit on |l U3| (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 20 rad/s2 times Iy"><Real unit="N.m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="torque_max_z" valueReference="124" causality="parameter" variability="fixed" initial="exact" description="Limit on |d U4| (section 8.5); 0 = no limit. Under profile = deployable, unless the host sets it: 3 rad/s2 times Iz"><Real unit="N.m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="anti_windup" valueReference="125" causality="parameter" variability="fixed" initial="exact" description="Freeze the tuning and the integrators of a channel while its output is limited (section 8.6). Under profile = deployable, unless the host sets it: true"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="k_iz" valueReference="126" causality="parameter" variability="fixed" initial="exact" description="Integral gain on the altitude error, s_z = c_z e_z + e_z_dot + k_iz int(e_z) (section 8.4); 0 = off. Under profile = deployable, unless the host sets it: 4"><Real unit="1/s2" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="k_ixy" valueReference="127" causality="parameter" variability="fixed" initial="exact" description="Integral gain on the x/y errors, position terms on e + k_ixy int(e) (section 8.4); 0 = off. Under profile = deployable, unless the host sets it: 1"><Real unit="1/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="per_second_tuning" valueReference="128" causality="parameter" variability="fixed" initial="exact" description="Take the tuning learning rates and momentum per second (alpha_z0_per_s .. momentum_tau) at the sample period T instead of alpha_z0, alpha_psi0, k_inc, k_dec, eta per sample (section 8.7). Under profile = deployable, unless the host sets it: true"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="alpha_z0_per_s" valueReference="129" causality="parameter" variability="fixed" initial="exact" description="Base learning rate of the z channel per second, alpha_z0 = alpha_z0_per_s T with per_second_tuning (section 8.7; default the paper's 0.01 at 1 ms)"><Real unit="1/s" start="10" min="0"/></ScalarVariable>
    <ScalarVariable name="alpha_psi0_per_s" valueReference="130" causality="parameter" variability="fixed" initial="exact" description="Base learning rate of the yaw channel per second, alpha_psi0 = alpha_psi0_per_s T with per_second_tuning (section 8.7; default the paper's 0.1 at 1 ms)"><Real unit="1/s" start="100" min="0"/></ScalarVariable>
    <ScalarVariable name="inc_per_s" valueReference="131" causality="parameter" variability="fixed" initial="exact" description="Learning-rate increase per second, k_inc = exp(inc_per_s T) with per_second_tuning (section 8.7; default ln(1.1)/1 ms)"><Real unit="1/s" start="95.31017980432493" min="0"/></ScalarVariable>
    <ScalarVariable name="dec_per_s" valueReference="132" causality="parameter" variability="fixed" initial="exact" description="Learning-rate decrease per second, k_dec = exp(dec_per_s T) with per_second_tuning (section 8.7; default ln(0.9)/1 ms)"><Real unit="1/s" start="-105.36051565782628" max="0"/></ScalarVariable>
    <ScalarVariable name="momentum_tau" valueReference="133" causality="parameter" variability="fixed" initial="exact" description="Momentum time constant, eta = exp(-T/momentum_tau) with per_second_tuning (section 8.7; 0 = no momentum; default 1 ms/ln 2, the paper's eta = 0.5 at 1 ms)"><Real unit="s" start="0.0014426950408889636" min="0"/></ScalarVariable>
    <ScalarVariable name="any_heading" valueReference="134" causality="parameter" variability="fixed" initial="exact" description="The x/y channels in the yaw frame, valid at every heading (section 8.3). Under profile = deployable, unless the host sets it: true"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="wrap_yaw_error" valueReference="135" causality="parameter" variability="fixed" initial="exact" description="Take the yaw error on the circle, in (-pi, pi] (section 8.2). Under profile = deployable, unless the host sets it: true"><Boolean start="false"/></ScalarVariable>
    <ScalarVariable name="rate_filter_tau" valueReference="136" causality="parameter" variability="fixed" initial="exact" description="Time constant of a first-order low-pass on the measured angular rates (section 8.1); 0 = off. Under profile = deployable, unless the host sets it: 0.005 s"><Real unit="s" start="0" min="0"/></ScalarVariable>
    <!-- issue 15: health of the controller (Reals, 0/1 and fractions), saved with the FMU state -->
    <ScalarVariable name="thrust_limited" valueReference="137" causality="output" variability="discrete" initial="calculated" description="1 when the thrust U1 of this sample was limited (thrust_min, thrust_max), else 0 (docs/equations.md section 8.9)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="tilt_limited" valueReference="138" causality="output" variability="discrete" initial="calculated" description="1 when a commanded roll or pitch of this sample was limited (tilt_max), else 0"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="tuning_frozen" valueReference="139" causality="output" variability="discrete" initial="calculated" description="1 when the anti-windup froze a tuning channel at this sample, else 0"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="thrust_limited_fraction" valueReference="140" causality="output" variability="discrete" initial="calculated" description="Fraction of the samples k = 0..K (this one included) with thrust_limited = 1"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="tilt_limited_fraction" valueReference="141" causality="output" variability="discrete" initial="calculated" description="Fraction of the samples k = 0..K (this one included) with tilt_limited = 1"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="tuning_frozen_fraction" valueReference="142" causality="output" variability="discrete" initial="calculated" description="Fraction of the samples k = 0..K (this one included) with tuning_frozen = 1"><Real unit="1"/></ScalarVariable>
  </ModelVariables>

  <ModelStructure>
    <Outputs>
      <Unknown name="U1" dependencies="@inputs"/>
      <Unknown name="U2" dependencies="@inputs"/>
      <Unknown name="U3" dependencies="@inputs"/>
      <Unknown name="U4" dependencies="@inputs"/>
      <Unknown name="s_z" dependencies="@inputs"/>
      <Unknown name="s_phi" dependencies="@inputs"/>
      <Unknown name="s_theta" dependencies="@inputs"/>
      <Unknown name="s_psi" dependencies="@inputs"/>
      <Unknown name="c_z" dependencies=""/>
      <Unknown name="eps_z" dependencies=""/>
      <Unknown name="c_psi" dependencies=""/>
      <Unknown name="eps_psi" dependencies=""/>
      <Unknown name="alpha_z" dependencies=""/>
      <Unknown name="alpha_psi" dependencies=""/>
      <Unknown name="phi_d" dependencies="@inputs"/>
      <Unknown name="theta_d" dependencies="@inputs"/>
      <Unknown name="tau_x" dependencies="@inputs"/>
      <Unknown name="tau_y" dependencies="@inputs"/>
      <Unknown name="tau_z" dependencies="@inputs"/>
      <Unknown name="T1" dependencies="@inputs"/>
      <Unknown name="T2" dependencies="@inputs"/>
      <Unknown name="T3" dependencies="@inputs"/>
      <Unknown name="T4" dependencies="@inputs"/>
      <Unknown name="w1" dependencies="@inputs"/>
      <Unknown name="w2" dependencies="@inputs"/>
      <Unknown name="w3" dependencies="@inputs"/>
      <Unknown name="w4" dependencies="@inputs"/>
      <Unknown name="mixer_saturated" dependencies="@inputs"/>
      <Unknown name="thrust_limited" dependencies="@inputs"/>
      <Unknown name="tilt_limited" dependencies="@inputs"/>
      <Unknown name="tuning_frozen" dependencies="@inputs"/>
      <Unknown name="thrust_limited_fraction" dependencies=""/>
      <Unknown name="tilt_limited_fraction" dependencies=""/>
      <Unknown name="tuning_frozen_fraction" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
