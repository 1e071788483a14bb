<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="GranularAbsorber" guid="{ec5bbc3e-a614-bec0-f261-34fa9b894a40}" description="Granular sloshing absorber: a sand-filled cylinder rolling on a circular track, DEM charge two-way coupled with the container (SI units)" generationTool="gsa 0.1.0" version="0.1.0" license="MIT OR Apache-2.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="GranularAbsorber" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="1">
      <BaseUnit/>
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
      <DisplayUnit name="g" factor="0.10197162129779283"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
      <DisplayUnit name="kN" factor="0.001"/>
    </Unit>
    <Unit name="kg.m/s">
      <BaseUnit kg="1" m="1" s="-1"/>
    </Unit>
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="kN/m" factor="0.001"/>
    </Unit>
    <Unit name="N.s/m">
      <BaseUnit kg="1" s="-1"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="g" factor="1000"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="kg/m3">
      <BaseUnit kg="1" m="-3"/>
    </Unit>
    <Unit name="Hz">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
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
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg.m2/s">
      <BaseUnit kg="1" m="2" s="-1"/>
    </Unit>
    <Unit name="J">
      <BaseUnit kg="1" m="2" s="-2"/>
      <DisplayUnit name="mJ" factor="1000"/>
    </Unit>
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
      <DisplayUnit name="mW" factor="1000"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialisation, steps refused, state get and set"/>
    <Category name="logStatusWarning" description="Calls that returned a warning"/>
    <Category name="logStatusDiscard" description="Calls that were discarded"/>
    <Category name="logStatusError" description="Calls refused with an error, with the reason"/>
    <Category name="logStatusFatal" description="Fatal errors (an internal error caught), with the reason"/>
    <Category name="logProgress" description="Progress of charge placement and settling"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="10" stepSize="0.001"/>
  <ModelVariables>
    <!-- index 1 -->
    <ScalarVariable name="a_x" valueReference="1" description="Absolute horizontal acceleration of the structure at the track, along the sway (m/s2)" causality="input" variability="continuous">
      <Real unit="m/s2" displayUnit="g" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="a_y" valueReference="2" description="Absolute vertical acceleration of the structure at the track, up positive, gravity excluded (m/s2)" causality="input" variability="continuous">
      <Real unit="m/s2" displayUnit="g" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="theta" valueReference="3" description="Tilt of the structure&apos;s top at the mounting point about the cylinder axis, counter-clockwise seen from +z; 0 for a floor that stays level (rad)" causality="input" variability="continuous">
      <Real unit="rad" displayUnit="deg" min="-0.5" max="0.5" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="theta_dot" valueReference="4" description="Rate of the tilt, d theta / dt (rad/s)" causality="input" variability="continuous">
      <Real unit="rad/s" min="-100" max="100" start="0"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="theta_ddot" valueReference="5" description="Angular acceleration of the tilt, held over the step (or linear through its input derivative); theta and theta_dot over the step follow from it (rad/s2)" causality="input" variability="continuous">
      <Real unit="rad/s2" min="-10000" max="10000" start="0"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="F_x" valueReference="10" description="Horizontal force of the absorber on the structure, impulse-averaged over the last step (N) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="F_y" valueReference="11" description="Vertical force of the absorber on the structure, impulse-averaged over the last step; -m_tot g at rest (N) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="phi" valueReference="12" description="Container angle on the track, phi = s / (R_t - R_o), 0 at the lowest point (rad) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="phi_dot" valueReference="13" description="Angular velocity of the container on the track, d phi / dt (rad/s) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="spin" valueReference="14" description="Container spin about its own axis, -s_dot / R_o when rolling without slip (rad/s) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="charge_kinetic_energy" valueReference="15" description="Kinetic energy of the sand charge, translation and rotation, in the track frame (J) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="J" displayUnit="mJ"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="dissipated_energy" valueReference="16" description="Energy dissipated by the charge and the track loss since initialisation (J) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="J" displayUnit="mJ"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="dissipation_power" valueReference="17" description="Mean dissipation power over the last step (W) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="W" displayUnit="mW"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="wall_contact_fraction" valueReference="18" description="Fraction of grains touching the cylindrical wall, mean over the last step (1) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="F_x_inst" valueReference="19" description="Horizontal force from the container&apos;s own force balance, mean over the DEM sub-steps of the last step (N) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="F_y_inst" valueReference="20" description="Vertical force from the container&apos;s own force balance, mean over the DEM sub-steps (N) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="momentum_x" valueReference="21" description="Momentum of container and charge relative to axes that move with the mounting point without turning, x: over a run, the sum of F_x h equals -m_tot times the integral of a_x minus its change (kg.m/s) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m/s"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="momentum_y" valueReference="22" description="Momentum of container and charge relative to axes that move with the mounting point without turning, y (kg.m/s) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m/s"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="M_z" valueReference="23" description="Moment of the absorber on the structure about the mounting point, counter-clockwise seen from +z, impulse-averaged over the last step (N.m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="angular_momentum_z" valueReference="24" description="Angular momentum of container and charge about the mounting point, spins included, relative to axes that move with it without turning (kg.m2/s) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="kg.m2/s"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="charge_mass" valueReference="30" description="Mass of the sand charge in the whole container (kg) Reads 0 until initialisation ends and the model is built." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="grain_count" valueReference="31" description="Number of grains simulated (in the slice when slice_length &gt; 0) (1) Reads 0 until initialisation ends and the model is built." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="1"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="total_mass" valueReference="32" description="Container plus charge, m_tot (kg) Reads 0 until initialisation ends and the model is built." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="kg"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="container_frequency" valueReference="33" description="Small-amplitude rolling frequency of the empty container on the track (Hz) Reads 0 until initialisation ends and the model is built." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="Hz"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="dem_time_step_used" valueReference="34" description="DEM time step in use (s) Reads 0 until initialisation ends and the model is built." causality="calculatedParameter" variability="fixed" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="track_radius" valueReference="100" description="Radius R_t of the concave circular track; tunes the pendulum (m; configuration key track.radius_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.001" max="1000" start="0.7"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="track_rolling_loss" valueReference="101" description="Viscous rolling loss c_roll of container on track (N.s/m; configuration key track.rolling_loss_n_s_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N.s/m" min="0" max="1000000" start="0"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="outer_radius" valueReference="102" description="Outer (rolling) radius R_o of the container (m; configuration key container.outer_radius_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0001" max="100" start="0.04"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="inner_radius" valueReference="103" description="Inner radius R_i of the grain space, at most the outer radius (m; configuration key container.inner_radius_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0001" max="100" start="0.0389"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="length" valueReference="104" description="Inner length of the container between its end walls (m; configuration key container.length_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0001" max="100" start="0.2"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="container_mass" valueReference="105" description="Container mass m_c, shell and end caps (kg; configuration key container.mass_kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000" start="0.1"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="polar_moment" valueReference="106" description="Container polar moment I_c about its axis; 0 leaves it out: derived from the geometry (shell and end caps) (kg.m2; configuration key container.polar_moment_kg_m2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0" max="1000000000" start="0"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="fill_level" valueReference="107" description="Bulk volume of the charge over the container&apos;s inner volume, 0 for an empty container; charge_mass_set &gt; 0 takes its place (1; configuration key charge.fill_level)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.01"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="charge_mass_set" valueReference="108" description="Charge mass in the whole container (the lab&apos;s 1 % was a weighed 7 g); 0 leaves it out: taken from the fill level (kg; configuration key charge.charge_mass_kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000000" start="0"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="diameter_min" valueReference="109" description="Smallest grain diameter; diameters are uniform between min and max (m; configuration key charge.diameter_min_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.000001" max="1" start="0.001"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="diameter_max" valueReference="110" description="Largest grain diameter (m; configuration key charge.diameter_max_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.000001" max="1" start="0.0014"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="grain_density" valueReference="111" description="Solid density of the grains (kg/m3; configuration key charge.density_kg_m3)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="1" max="100000" start="2645"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="bulk_density" valueReference="112" description="Loose bulk density of the charge, converts fill level to mass, at most the grain density (kg/m3; configuration key charge.bulk_density_kg_m3)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="1" max="100000" start="1600"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="k_n" valueReference="113" description="Normal contact stiffness k_n of the linear spring-dashpot law (N/m; configuration key material.k_n_n_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000" start="600"/>
    </ScalarVariable>
    <!-- index 40 -->
    <ScalarVariable name="restitution" valueReference="114" description="Coefficient of restitution e, grain-grain; from 0.2079 (the clamped law&apos;s limit at damping ratio 1/sqrt 2) to 1 (1; configuration key material.restitution)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.2079" max="1" start="0.75"/>
    </ScalarVariable>
    <!-- index 41 -->
    <ScalarVariable name="friction" valueReference="115" description="Grain-grain Coulomb friction coefficient mu (1; configuration key material.friction)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="0.7"/>
    </ScalarVariable>
    <!-- index 42 -->
    <ScalarVariable name="wall_friction" valueReference="116" description="Grain-wall Coulomb friction coefficient (1; configuration key material.wall_friction)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="0.7"/>
    </ScalarVariable>
    <!-- index 43 -->
    <ScalarVariable name="rolling_friction" valueReference="117" description="Rolling friction coefficient mu_r, standing in for grain shape; 0.1 calibrated with gsa repose to a dynamic angle of repose of 33 degrees (dry sand: 30-35), 0 for smooth spheres (1; configuration key material.rolling_friction)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="10" start="0.1"/>
    </ScalarVariable>
    <!-- index 44 -->
    <ScalarVariable name="rolling_damping" valueReference="125" description="Viscous damping ratio eta_r of the rolling resistance (Ai et al. 2011, model C): dashpot 2 eta_r sqrt(I_r k_r), idle at the cap (1; configuration key material.rolling_damping)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0.3"/>
    </ScalarVariable>
    <!-- index 45 -->
    <ScalarVariable name="dem_time_step" valueReference="118" description="DEM time step; 0 picks t_c / dt_fraction from the lightest pair (s; configuration key solver.dt_s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="0.01" start="0"/>
    </ScalarVariable>
    <!-- index 46 -->
    <ScalarVariable name="slice_length" valueReference="119" description="Simulate a periodic axial slice of this length standing in for the whole length (at least two cut-offs); 0 leaves it out: the whole length is simulated (m; configuration key charge.slice_length_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0" max="100" start="0"/>
    </ScalarVariable>
    <!-- index 47 -->
    <ScalarVariable name="initial_angle" valueReference="120" description="Initial container angle on a circular track, phi = s / L; the charge settles there, held (rad; configuration key initial.angle_rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" displayUnit="deg" min="-1.5" max="1.5" start="0"/>
    </ScalarVariable>
    <!-- index 48 -->
    <ScalarVariable name="wall_restitution" valueReference="121" description="Coefficient of restitution against the walls, 0.2079 to 1; 0 leaves it out: the grain-grain restitution (1; configuration key material.wall_restitution)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 49 -->
    <ScalarVariable name="settle_max_time" valueReference="122" description="Longest settling of the charge at start-up (s; configuration key solver.settle_max_s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="1000" start="2"/>
    </ScalarVariable>
    <!-- index 50 -->
    <ScalarVariable name="settle_speed" valueReference="123" description="Settling ends when the RMS grain speed falls below this; then every grain is stopped (m/s; configuration key solver.settle_speed_m_s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s" min="0.000000001" max="1" start="0.001"/>
    </ScalarVariable>
    <!-- index 51 -->
    <ScalarVariable name="track_height" valueReference="124" description="Height h_t of the track&apos;s lowest point above the mounting point O, about which the floor tilts (m; configuration key mount.track_height_m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-10" max="10" start="0"/>
    </ScalarVariable>
    <!-- index 52 -->
    <ScalarVariable name="initial_tilt" valueReference="126" description="Tilt theta_0 of the floor the absorber rests on before the start: the container rests at the tilted track&apos;s lowest point, initial.angle_rad from it, and the charge settles under the tilted gravity; coupled runs take it from the structure at release, an FMU from its theta input when that is not 0 (rad; configuration key initial.tilt_rad)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="rad" min="-0.5" max="0.5" start="0"/>
    </ScalarVariable>
    <!-- index 53 -->
    <ScalarVariable name="seed" valueReference="0" description="Seed of grain diameters and placement (1; configuration key charge.seed)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="2147483647" start="1"/>
    </ScalarVariable>
    <!-- index 54 -->
    <ScalarVariable name="threads" valueReference="1" description="Worker threads; 0 uses all cores. Results do not depend on it (1; configuration key solver.threads)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1024" start="0"/>
    </ScalarVariable>
    <!-- index 55 -->
    <ScalarVariable name="superquadric" valueReference="2" description="Grain shape: 0 spheres of the drawn diameters; 1 superquadrics of the same volumes, with the aspect and blockiness ranges below (1; configuration key charge.superquadric)" causality="parameter" variability="fixed" initial="exact">
      <Integer min="0" max="1" start="0"/>
    </ScalarVariable>
    <!-- index 56 -->
    <ScalarVariable name="aspect_b_min" valueReference="128" description="Smallest middle over longest half-axis, b / a, of a superquadric grain; drawn uniform between min and max (1; configuration key charge.aspect_b_min)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.2" max="1" start="1"/>
    </ScalarVariable>
    <!-- index 57 -->
    <ScalarVariable name="aspect_b_max" valueReference="129" description="Largest middle over longest half-axis, b / a (1; configuration key charge.aspect_b_max)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.2" max="1" start="1"/>
    </ScalarVariable>
    <!-- index 58 -->
    <ScalarVariable name="aspect_c_min" valueReference="130" description="Smallest shortest over longest half-axis, c / a, at most b / a (drawn below it) (1; configuration key charge.aspect_c_min)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.2" max="1" start="1"/>
    </ScalarVariable>
    <!-- index 59 -->
    <ScalarVariable name="aspect_c_max" valueReference="131" description="Largest shortest over longest half-axis, c / a (1; configuration key charge.aspect_c_max)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0.2" max="1" start="1"/>
    </ScalarVariable>
    <!-- index 60 -->
    <ScalarVariable name="blockiness_n1_min" valueReference="132" description="Smallest blockiness exponent n1 (along the shortest axis) of a superquadric grain: 2 round, 10 nearly a box; uniform between min and max (1; configuration key charge.blockiness_n1_min)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="2" max="10" start="2"/>
    </ScalarVariable>
    <!-- index 61 -->
    <ScalarVariable name="blockiness_n1_max" valueReference="133" description="Largest blockiness exponent n1 (1; configuration key charge.blockiness_n1_max)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="2" max="10" start="2"/>
    </ScalarVariable>
    <!-- index 62 -->
    <ScalarVariable name="blockiness_n2_min" valueReference="134" description="Smallest blockiness exponent n2 (in the plane of the two longer axes) (1; configuration key charge.blockiness_n2_min)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="2" max="10" start="2"/>
    </ScalarVariable>
    <!-- index 63 -->
    <ScalarVariable name="blockiness_n2_max" valueReference="135" description="Largest blockiness exponent n2 (1; configuration key charge.blockiness_n2_max)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="2" max="10" start="2"/>
    </ScalarVariable>
    <!-- index 64 -->
    <ScalarVariable name="snapshots_s" valueReference="127" description="Simulated time between VTK snapshots of the charge, 0 for none: the FMU writes them, with the dissipation maps, into &lt;instanceName&gt;.snapshots/ in the master&apos;s working directory, the bridge into &lt;id&gt;.snapshots/ under its snapshots_dir (s)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="s" min="0" max="10000" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="6" dependencies=""/>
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
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="17"/>
      <Unknown index="18"/>
      <Unknown index="19"/>
      <Unknown index="20"/>
      <Unknown index="21"/>
      <Unknown index="22"/>
      <Unknown index="23"/>
      <Unknown index="24"/>
      <Unknown index="25"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
