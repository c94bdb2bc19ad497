<?xml version="1.0" encoding="UTF-8"?>
<!--
  Source of the QuadrotorPlant modelDescription. build.rs reads this file, checks it, derives the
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
  modelName="QuadrotorPlant"
  guid="@GUID@"
  description="Quadrotor rigid-body plant (Euler angles, thrust and torque inputs) of 'Improved BP network based sliding model tracking control for a quadrotor UAV', integrated with RK4; optional rigid-body dynamics, rotors, drag, wind, sensors, floor and vehicle presets (all off by default)"
  generationTool="quadrotor-fmu"
  variableNamingConvention="flat"
  numberOfEventIndicators="0">

  <CoSimulation
    modelIdentifier="QuadrotorPlant"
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
    <Unit name="rad"><BaseUnit rad="1"/></Unit>
    <Unit name="rad/s"><BaseUnit rad="1" s="-1"/></Unit>
    <Unit name="kg"><BaseUnit kg="1"/></Unit>
    <Unit name="kg.m2"><BaseUnit kg="1" m="2"/></Unit>
    <Unit name="m/s2"><BaseUnit m="1" s="-2"/></Unit>
    <Unit name="N"><BaseUnit kg="1" m="1" s="-2"/></Unit>
    <Unit name="s"><BaseUnit s="1"/></Unit>
    <Unit name="1"><BaseUnit/></Unit>
    <Unit name="N.s/m"><BaseUnit kg="1" s="-1"/></Unit>
    <Unit name="N.s2/m2"><BaseUnit kg="1" m="-1"/></Unit>
    <Unit name="N.m.s/rad"><BaseUnit kg="1" m="2" s="-1" rad="-1"/></Unit>
    <Unit name="N.s2/rad2"><BaseUnit kg="1" m="1" rad="-2"/></Unit>
    <Unit name="N.m.s2/rad2"><BaseUnit kg="1" m="2" rad="-2"/></Unit>
  </UnitDefinitions>

  <TypeDefinitions>
    <SimpleType name="Dynamics">
      <Enumeration>
        <Item name="paper" value="1" description="The paper's Euler-angle-rate model (docs/equations.md section 1)"/>
        <Item name="rigid_body" value="2" description="Newton-Euler with body rates and a unit quaternion (docs/plant-options.md section 1)"/>
      </Enumeration>
    </SimpleType>
    <SimpleType name="Actuation">
      <Enumeration>
        <Item name="direct" value="1" description="U1..U4 act directly (the paper)"/>
        <Item name="rotors" value="2" description="Rotor speed commands w1..w4 through the motor model (docs/plant-options.md section 2)"/>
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

  <DefaultExperiment startTime="0" stopTime="60" stepSize="0.001"/>

  <VendorAnnotations>
    <Tool name="fmi2-codegen">
      <Groups>
        <Group name="state" type="State" description="The plant state X: position x, y, z (inertial frame), Euler angles phi, theta, psi, then their rates (docs/equations.md section 1)" variables="x y z phi theta psi x_dot y_dot z_dot phi_dot theta_dot psi_dot"/>
        <Group name="plant_options" type="PlantOptionReals" description="The Real plant options shared by QuadrotorPlant and QuadrotorClosedLoop: rotor model, drag, wind, gust, turbulence and sensor noise (docs/plant-options.md sections 2 to 5)" variables="rotor1_x rotor1_y rotor2_x rotor2_y rotor3_x rotor3_y rotor4_x rotor4_y k_thrust k_torque tau_motor w_min w_max drag_lin_x drag_lin_y drag_lin_z drag_quad_x drag_quad_y drag_quad_z drag_ang_x drag_ang_y drag_ang_z wind_mean_x wind_mean_y wind_mean_z gust_start gust_duration gust_amp_x gust_amp_y gust_amp_z turb_sigma_u turb_sigma_v turb_sigma_w turb_length_u turb_length_v turb_length_w turb_airspeed turb_sample noise_pos noise_angle noise_vel noise_rate"/>
      </Groups>
    </Tool>
  </VendorAnnotations>

  <ModelVariables>
    <!-- states: outputs whose start values are the initial state -->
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
    <!-- inputs, held constant over a communication step -->
    <ScalarVariable name="U1" valueReference="12" causality="input" variability="continuous" description="Total thrust U1"><Real unit="N" start="0"/></ScalarVariable>
    <ScalarVariable name="U2" valueReference="13" causality="input" variability="continuous" description="Roll input U2 (roll torque = l*U2)"><Real unit="N" start="0"/></ScalarVariable>
    <ScalarVariable name="U3" valueReference="14" causality="input" variability="continuous" description="Pitch input U3 (pitch torque = l*U3)"><Real unit="N" start="0"/></ScalarVariable>
    <ScalarVariable name="U4" valueReference="15" causality="input" variability="continuous" description="Yaw input U4 (yaw torque = d*U4)"><Real unit="N" start="0"/></ScalarVariable>
    <!-- parameters (paper Table 1) -->
    <ScalarVariable name="m" valueReference="16" causality="parameter" variability="fixed" initial="exact" description="Mass"><Real unit="kg" start="1.1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="l" valueReference="17" causality="parameter" variability="fixed" initial="exact" description="Arm length from the centre to a rotor"><Real unit="m" start="0.21" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="Ix" valueReference="18" causality="parameter" variability="fixed" initial="exact" description="Moment of inertia about the body x axis"><Real unit="kg.m2" start="1.22" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="Iy" valueReference="19" causality="parameter" variability="fixed" initial="exact" description="Moment of inertia about the body y axis"><Real unit="kg.m2" start="1.22" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="Iz" valueReference="20" causality="parameter" variability="fixed" initial="exact" description="Moment of inertia about the body z axis"><Real unit="kg.m2" start="2.2" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="g" valueReference="21" causality="parameter" variability="fixed" initial="exact" description="Gravitational acceleration"><Real unit="m/s2" start="9.8" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="d" valueReference="22" causality="parameter" variability="fixed" initial="exact" description="Yaw-moment coefficient: yaw torque = d*U4"><Real unit="m" start="1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="k" valueReference="23" causality="parameter" variability="fixed" initial="exact" description="Rotor thrust coefficient of the paper's mixer (Eq 3); not used by the closed loop, which takes U1..U4 directly"><Real unit="1" start="2" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="max_step" valueReference="24" causality="parameter" variability="fixed" initial="exact" description="Largest RK4 sub-step; a communication step h is split into ceil(h/max_step) equal sub-steps"><Real unit="s" start="0.001" min="5e-324"/></ScalarVariable>
    <!-- options of issue 14 (docs/plant-options.md); every default keeps the paper plant above, bit for bit -->
    <ScalarVariable name="dynamics" valueReference="25" causality="parameter" variability="fixed" initial="exact" description="Equations of motion: 1 paper (the Euler-angle-rate model above, the default), 2 rigid_body (Newton-Euler with body rates and a quaternion; docs/plant-options.md section 1)"><Enumeration declaredType="Dynamics" start="1"/></ScalarVariable>
    <ScalarVariable name="actuation" valueReference="26" causality="parameter" variability="fixed" initial="exact" description="What drives the plant: 1 direct (U1..U4, the default), 2 rotors (rotor speed commands w1..w4 through the motor model; docs/plant-options.md section 2)"><Enumeration declaredType="Actuation" start="1"/></ScalarVariable>
    <ScalarVariable name="vehicle" valueReference="27" causality="parameter" variability="fixed" initial="exact" description="Airframe: 1 paper (the explicit parameters m, l, Ix, Iy, Iz, d, the rotor model and the drag coefficients, the default), 2 px4_sih_1kg, 3 crazyflie2 (the preset's airframe; the explicit m, l, Ix, Iy, Iz, d, rotor geometry, k_thrust, k_torque, tau_motor, w_min, w_max and drag coefficients are then ignored; g and max_step are always the parameters'; docs/plant-options.md section 8)"><Enumeration declaredType="Vehicle" start="1"/></ScalarVariable>
    <ScalarVariable name="ground" valueReference="28" causality="parameter" variability="fixed" initial="exact" description="A floor at z = 0: after each RK4 sub-step with z &lt;= 0, z is set to 0 and a downward z_dot to 0 (no bounce, no friction; docs/plant-options.md section 6)"><Boolean start="false"/></ScalarVariable>
    <!-- inputs of the options, held constant over a communication step -->
    <ScalarVariable name="w1" valueReference="29" causality="input" variability="continuous" description="Rotor 1 speed command (used when actuation = rotors), clamped to [w_min, w_max]"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="w2" valueReference="30" causality="input" variability="continuous" description="Rotor 2 speed command (used when actuation = rotors), clamped to [w_min, w_max]"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="w3" valueReference="31" causality="input" variability="continuous" description="Rotor 3 speed command (used when actuation = rotors), clamped to [w_min, w_max]"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="w4" valueReference="32" causality="input" variability="continuous" description="Rotor 4 speed command (used when actuation = rotors), clamped to [w_min, w_max]"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="wind_x" valueReference="33" causality="input" variability="continuous" description="Wind along world x from the host, added to the internal wind model; acts through the translational drag"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="wind_y" valueReference="34" causality="input" variability="continuous" description="Wind along world y from the host, added to the internal wind model; acts through the translational drag"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="wind_z" valueReference="35" causality="input" variability="continuous" description="Wind along world z from the host, added to the internal wind model; acts through the translational drag"><Real unit="m/s" start="0"/></ScalarVariable>
    <!-- rotor model (actuation = rotors); the defaults are the paper preset's rotor model, which is not from the paper (docs/plant-options.md section 8) -->
    <ScalarVariable name="rotor1_x" valueReference="36" causality="parameter" variability="fixed" initial="exact" description="Rotor 1 position along the body x axis (FLU; default: the paper plus layout of arm l = 0.21 m) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor1_y" valueReference="37" causality="parameter" variability="fixed" initial="exact" description="Rotor 1 position along the body y axis (FLU) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0.21"/></ScalarVariable>
    <ScalarVariable name="rotor1_dir" valueReference="38" causality="parameter" variability="fixed" initial="exact" description="Rotor 1 spin: +1 counter-clockwise seen from above, -1 clockwise (ignored when vehicle is 2 or 3: the preset's value is used)"><Integer start="1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="rotor2_x" valueReference="39" causality="parameter" variability="fixed" initial="exact" description="Rotor 2 position along the body x axis (FLU; default: the paper plus layout of arm l = 0.21 m) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="-0.21"/></ScalarVariable>
    <ScalarVariable name="rotor2_y" valueReference="40" causality="parameter" variability="fixed" initial="exact" description="Rotor 2 position along the body y axis (FLU) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor2_dir" valueReference="41" causality="parameter" variability="fixed" initial="exact" description="Rotor 2 spin: +1 counter-clockwise seen from above, -1 clockwise (ignored when vehicle is 2 or 3: the preset's value is used)"><Integer start="-1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="rotor3_x" valueReference="42" causality="parameter" variability="fixed" initial="exact" description="Rotor 3 position along the body x axis (FLU; default: the paper plus layout of arm l = 0.21 m) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor3_y" valueReference="43" causality="parameter" variability="fixed" initial="exact" description="Rotor 3 position along the body y axis (FLU) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="-0.21"/></ScalarVariable>
    <ScalarVariable name="rotor3_dir" valueReference="44" causality="parameter" variability="fixed" initial="exact" description="Rotor 3 spin: +1 counter-clockwise seen from above, -1 clockwise (ignored when vehicle is 2 or 3: the preset's value is used)"><Integer start="1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="rotor4_x" valueReference="45" causality="parameter" variability="fixed" initial="exact" description="Rotor 4 position along the body x axis (FLU; default: the paper plus layout of arm l = 0.21 m) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0.21"/></ScalarVariable>
    <ScalarVariable name="rotor4_y" valueReference="46" causality="parameter" variability="fixed" initial="exact" description="Rotor 4 position along the body y axis (FLU) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="rotor4_dir" valueReference="47" causality="parameter" variability="fixed" initial="exact" description="Rotor 4 spin: +1 counter-clockwise seen from above, -1 clockwise (ignored when vehicle is 2 or 3: the preset's value is used)"><Integer start="-1" min="-1" max="1"/></ScalarVariable>
    <ScalarVariable name="k_thrust" valueReference="48" causality="parameter" variability="fixed" initial="exact" description="Rotor thrust coefficient: T = k_thrust w^2 (the default is not from the paper, which gives no rotor constants) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s2/rad2" start="1e-05" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="k_torque" valueReference="49" causality="parameter" variability="fixed" initial="exact" description="Rotor drag-torque coefficient: torque = k_torque w^2 (default d k_thrust, so that the yaw torque is d U4) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.m.s2/rad2" start="1e-05" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="tau_motor" valueReference="50" causality="parameter" variability="fixed" initial="exact" description="Motor time constant of the first-order lag from the command to the rotor speed; 0: no lag (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="w_min" valueReference="51" causality="parameter" variability="fixed" initial="exact" description="Smallest rotor speed: commands are clamped to [w_min, w_max] (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="rad/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="w_max" valueReference="52" causality="parameter" variability="fixed" initial="exact" description="Largest rotor speed (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="rad/s" start="10000" min="0"/></ScalarVariable>
    <!-- drag against the air-relative velocity, body axes (docs/plant-options.md section 3) -->
    <ScalarVariable name="drag_lin_x" valueReference="53" causality="parameter" variability="fixed" initial="exact" description="Linear drag coefficient along the body x axis (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s/m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_lin_y" valueReference="54" causality="parameter" variability="fixed" initial="exact" description="Linear drag coefficient along the body y axis (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s/m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_lin_z" valueReference="55" causality="parameter" variability="fixed" initial="exact" description="Linear drag coefficient along the body z axis (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s/m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_quad_x" valueReference="56" causality="parameter" variability="fixed" initial="exact" description="Quadratic drag coefficient along the body x axis (force = -|v| drag_quad v per axis) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s2/m2" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_quad_y" valueReference="57" causality="parameter" variability="fixed" initial="exact" description="Quadratic drag coefficient along the body y axis (force = -|v| drag_quad v per axis) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s2/m2" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_quad_z" valueReference="58" causality="parameter" variability="fixed" initial="exact" description="Quadratic drag coefficient along the body z axis (force = -|v| drag_quad v per axis) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.s2/m2" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_ang_x" valueReference="59" causality="parameter" variability="fixed" initial="exact" description="Rotational damping about the body x axis (torque = -drag_ang rate) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.m.s/rad" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_ang_y" valueReference="60" causality="parameter" variability="fixed" initial="exact" description="Rotational damping about the body y axis (torque = -drag_ang rate) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.m.s/rad" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="drag_ang_z" valueReference="61" causality="parameter" variability="fixed" initial="exact" description="Rotational damping about the body z axis (torque = -drag_ang rate) (ignored when vehicle is 2 or 3: the preset's value is used)"><Real unit="N.m.s/rad" start="0" min="0"/></ScalarVariable>
    <!-- internal wind model, world frame (docs/plant-options.md section 4) -->
    <ScalarVariable name="wind_mean_x" valueReference="62" causality="parameter" variability="fixed" initial="exact" description="Mean wind along world x"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="wind_mean_y" valueReference="63" causality="parameter" variability="fixed" initial="exact" description="Mean wind along world y"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="wind_mean_z" valueReference="64" causality="parameter" variability="fixed" initial="exact" description="Mean wind along world z"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="gust_start" valueReference="65" causality="parameter" variability="fixed" initial="exact" description="Start time of the 1 - cosine gust"><Real unit="s" start="0"/></ScalarVariable>
    <ScalarVariable name="gust_duration" valueReference="66" causality="parameter" variability="fixed" initial="exact" description="Duration of the gust"><Real unit="s" start="1" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="gust_amp_x" valueReference="67" causality="parameter" variability="fixed" initial="exact" description="Peak gust velocity along world x, reached at gust_start + gust_duration/2 (0: no gust)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="gust_amp_y" valueReference="68" causality="parameter" variability="fixed" initial="exact" description="Peak gust velocity along world y, reached at gust_start + gust_duration/2 (0: no gust)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="gust_amp_z" valueReference="69" causality="parameter" variability="fixed" initial="exact" description="Peak gust velocity along world z, reached at gust_start + gust_duration/2 (0: no gust)"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="turb_sigma_u" valueReference="70" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence intensity of component u (u along the horizontal mean wind, or world x without one; v to its left; w up); all three 0: no turbulence"><Real unit="m/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="turb_sigma_v" valueReference="71" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence intensity of component v (u along the horizontal mean wind, or world x without one; v to its left; w up); all three 0: no turbulence"><Real unit="m/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="turb_sigma_w" valueReference="72" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence intensity of component w (u along the horizontal mean wind, or world x without one; v to its left; w up); all three 0: no turbulence"><Real unit="m/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="turb_length_u" valueReference="73" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence length scale of component u"><Real unit="m" start="100" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_length_v" valueReference="74" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence length scale of component v"><Real unit="m" start="100" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_length_w" valueReference="75" causality="parameter" variability="fixed" initial="exact" description="Dryden turbulence length scale of component w"><Real unit="m" start="100" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_airspeed" valueReference="76" causality="parameter" variability="fixed" initial="exact" description="Speed at which the frozen turbulence field passes the vehicle (for a hovering vehicle: the mean wind speed)"><Real unit="m/s" start="5" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_sample" valueReference="77" causality="parameter" variability="fixed" initial="exact" description="Sample step of the turbulence, held in between"><Real unit="s" start="0.01" min="5e-324"/></ScalarVariable>
    <ScalarVariable name="turb_form" valueReference="78" causality="parameter" variability="fixed" initial="exact" description="Shaping filters: 1 mil_f_8785c (first order for u, second order for v and w), 2 first_order (first order for all three)"><Enumeration declaredType="TurbulenceForm" start="1"/></ScalarVariable>
    <ScalarVariable name="turb_seed" valueReference="79" causality="parameter" variability="fixed" initial="exact" description="Seed of the turbulence generator (as an unsigned 64-bit seed: the value's 32-bit two's-complement pattern, so -1 is 4294967295)"><Integer start="1"/></ScalarVariable>
    <!-- sensors: the meas_* outputs = truth + bias + noise, delayed (docs/plant-options.md section 5) -->
    <ScalarVariable name="noise_pos" valueReference="80" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the position noise on meas_x, meas_y, meas_z"><Real unit="m" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="noise_angle" valueReference="81" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the angle noise on meas_phi, meas_theta, meas_psi"><Real unit="rad" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="noise_vel" valueReference="82" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the velocity noise on meas_x_dot, meas_y_dot, meas_z_dot"><Real unit="m/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="noise_rate" valueReference="83" causality="parameter" variability="fixed" initial="exact" description="Standard deviation of the rate noise on meas_phi_dot, meas_theta_dot, meas_psi_dot, meas_p, meas_q, meas_r"><Real unit="rad/s" start="0" min="0"/></ScalarVariable>
    <ScalarVariable name="bias_x" valueReference="84" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_x"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_y" valueReference="85" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_y"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_z" valueReference="86" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_z"><Real unit="m" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_phi" valueReference="87" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_phi"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_theta" valueReference="88" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_theta"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_psi" valueReference="89" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_psi"><Real unit="rad" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_x_dot" valueReference="90" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_x_dot"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_y_dot" valueReference="91" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_y_dot"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_z_dot" valueReference="92" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_z_dot"><Real unit="m/s" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_phi_dot" valueReference="93" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_phi_dot"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_theta_dot" valueReference="94" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_theta_dot"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_psi_dot" valueReference="95" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_psi_dot"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_p" valueReference="96" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_p"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_q" valueReference="97" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_q"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="bias_r" valueReference="98" causality="parameter" variability="fixed" initial="exact" description="Constant bias of meas_r"><Real unit="rad/s" start="0"/></ScalarVariable>
    <ScalarVariable name="sensor_delay" valueReference="99" causality="parameter" variability="fixed" initial="exact" description="Delay of the meas_* outputs in samples (one sample per communication point)"><Integer start="0" min="0" max="100"/></ScalarVariable>
    <ScalarVariable name="sensor_seed" valueReference="100" causality="parameter" variability="fixed" initial="exact" description="Seed of the sensor noise generator (as an unsigned 64-bit seed: the value's 32-bit two's-complement pattern, so -1 is 4294967295)"><Integer start="1"/></ScalarVariable>
    <!-- outputs of the options, calculated from the plant's state -->
    <ScalarVariable name="p" valueReference="101" causality="output" variability="continuous" initial="calculated" description="Body rate p (body frame, FLU)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="q" valueReference="102" causality="output" variability="continuous" initial="calculated" description="Body rate q (body frame, FLU)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="r" valueReference="103" causality="output" variability="continuous" initial="calculated" description="Body rate r (body frame, FLU)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="q0" valueReference="104" causality="output" variability="continuous" initial="calculated" description="Attitude quaternion, scalar part (scalar first, body to world)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="q1" valueReference="105" causality="output" variability="continuous" initial="calculated" description="Attitude quaternion, x part (scalar first, body to world)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="q2" valueReference="106" causality="output" variability="continuous" initial="calculated" description="Attitude quaternion, y part (scalar first, body to world)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="q3" valueReference="107" causality="output" variability="continuous" initial="calculated" description="Attitude quaternion, z part (scalar first, body to world)"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="rotor1_speed" valueReference="108" causality="output" variability="continuous" initial="calculated" description="Rotor 1 speed (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="rotor2_speed" valueReference="109" causality="output" variability="continuous" initial="calculated" description="Rotor 2 speed (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="rotor3_speed" valueReference="110" causality="output" variability="continuous" initial="calculated" description="Rotor 3 speed (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="rotor4_speed" valueReference="111" causality="output" variability="continuous" initial="calculated" description="Rotor 4 speed (actuation = rotors; 0 under direct actuation)"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="wind_model_x" valueReference="112" causality="output" variability="continuous" initial="calculated" description="Internal wind along world x at the current time: mean + gust + turbulence (the input wind_x comes on top)"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="wind_model_y" valueReference="113" causality="output" variability="continuous" initial="calculated" description="Internal wind along world y at the current time: mean + gust + turbulence (the input wind_y comes on top)"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="wind_model_z" valueReference="114" causality="output" variability="continuous" initial="calculated" description="Internal wind along world z at the current time: mean + gust + turbulence (the input wind_z comes on top)"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="meas_x" valueReference="115" causality="output" variability="continuous" initial="calculated" description="Measured position x: truth + bias + noise, delayed by sensor_delay samples"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="meas_y" valueReference="116" causality="output" variability="continuous" initial="calculated" description="Measured position y: truth + bias + noise, delayed by sensor_delay samples"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="meas_z" valueReference="117" causality="output" variability="continuous" initial="calculated" description="Measured height z: truth + bias + noise, delayed by sensor_delay samples"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="meas_phi" valueReference="118" causality="output" variability="continuous" initial="calculated" description="Measured roll angle: truth + bias + noise, delayed by sensor_delay samples"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="meas_theta" valueReference="119" causality="output" variability="continuous" initial="calculated" description="Measured pitch angle: truth + bias + noise, delayed by sensor_delay samples"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="meas_psi" valueReference="120" causality="output" variability="continuous" initial="calculated" description="Measured yaw angle: truth + bias + noise, delayed by sensor_delay samples"><Real unit="rad"/></ScalarVariable>
    <ScalarVariable name="meas_x_dot" valueReference="121" causality="output" variability="continuous" initial="calculated" description="Measured velocity dx/dt: truth + bias + noise, delayed by sensor_delay samples"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="meas_y_dot" valueReference="122" causality="output" variability="continuous" initial="calculated" description="Measured velocity dy/dt: truth + bias + noise, delayed by sensor_delay samples"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="meas_z_dot" valueReference="123" causality="output" variability="continuous" initial="calculated" description="Measured velocity dz/dt: truth + bias + noise, delayed by sensor_delay samples"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="meas_phi_dot" valueReference="124" causality="output" variability="continuous" initial="calculated" description="Measured roll rate (Euler-angle rate): truth + bias + noise, delayed by sensor_delay samples"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="meas_theta_dot" valueReference="125" causality="output" variability="continuous" initial="calculated" description="Measured pitch rate (Euler-angle rate): truth + bias + noise, delayed by sensor_delay samples"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="meas_psi_dot" valueReference="126" causality="output" variability="continuous" initial="calculated" description="Measured yaw rate (Euler-angle rate): truth + bias + noise, delayed by sensor_delay samples"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="meas_p" valueReference="127" causality="output" variability="continuous" initial="calculated" description="Measured body rate p: truth + bias + noise, delayed by sensor_delay samples"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="meas_q" valueReference="128" causality="output" variability="continuous" initial="calculated" description="Measured body rate q: truth + bias + noise, delayed by sensor_delay samples"><Real unit="rad/s"/></ScalarVariable>
    <ScalarVariable name="meas_r" valueReference="129" causality="output" variability="continuous" initial="calculated" description="Measured body rate r: truth + bias + noise, delayed by sensor_delay samples"><Real unit="rad/s"/></ScalarVariable>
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
      <Unknown name="wind_model_x" dependencies=""/>
      <Unknown name="wind_model_y" dependencies=""/>
      <Unknown name="wind_model_z" dependencies=""/>
      <Unknown name="meas_x" dependencies=""/>
      <Unknown name="meas_y" dependencies=""/>
      <Unknown name="meas_z" dependencies=""/>
      <Unknown name="meas_phi" dependencies=""/>
      <Unknown name="meas_theta" dependencies=""/>
      <Unknown name="meas_psi" dependencies=""/>
      <Unknown name="meas_x_dot" dependencies=""/>
      <Unknown name="meas_y_dot" dependencies=""/>
      <Unknown name="meas_z_dot" dependencies=""/>
      <Unknown name="meas_phi_dot" dependencies=""/>
      <Unknown name="meas_theta_dot" dependencies=""/>
      <Unknown name="meas_psi_dot" dependencies=""/>
      <Unknown name="meas_p" dependencies=""/>
      <Unknown name="meas_q" dependencies=""/>
      <Unknown name="meas_r" dependencies=""/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>
