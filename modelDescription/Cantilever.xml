<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Cantilever" guid="{ffc2e68f-4ebe-1919-e318-6a4f49aa31c6}" description="Vertical cantilevered strip of Euler-Bernoulli beam elements with a tip mass, stepped exactly; ground acceleration and the absorber&apos;s force and moment in, the tip&apos;s sway and tilt out (SI units)" generationTool="gsa 0.1.0" version="0.1.0" license="MIT OR Apache-2.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="Cantilever" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="rad">
      <BaseUnit rad="1"/>
      <DisplayUnit name="deg" factor="57.29577951308232"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="Pa">
      <BaseUnit kg="1" m="-1" s="-2"/>
      <DisplayUnit name="GPa" factor="0.000000001"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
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
    <ScalarVariable name="a_g" valueReference="1" description="Ground acceleration, horizontal (m/s2); linear over a step when its derivative is set" causality="input" variability="continuous">
      <Real unit="m/s2" displayUnit="g" min="-1000" max="1000" start="0"/>
    </ScalarVariable>
    <!-- index 2 -->
    <ScalarVariable name="F_absorber" valueReference="2" description="Horizontal force of the absorber on the tip, held over the step (N)" causality="input" variability="continuous">
      <Real unit="N" displayUnit="kN" min="-1000000000000" max="1000000000000" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="M_absorber" valueReference="3" description="Moment of the absorber on the tip about +z (counter-clockwise), held over the step (N.m)" causality="input" variability="continuous">
      <Real unit="N.m" min="-1000000000000" max="1000000000000" start="0"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="a_tip" valueReference="10" description="Absolute horizontal acceleration of the tip under the current F_absorber and M_absorber (m/s2) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="x_tip" valueReference="11" description="Tip displacement relative to the ground (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="v_tip" valueReference="12" description="Tip velocity relative to the ground (m/s) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="theta" valueReference="13" description="Tilt of the tip about +z, counter-clockwise; -dw/dy, so a tip swayed to +x tilts clockwise (rad) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad" displayUnit="deg"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="theta_dot" valueReference="14" description="Rate of the tip&apos;s tilt (rad/s) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="theta_ddot" valueReference="15" description="Angular acceleration of the tip&apos;s tilt under the current F_absorber and M_absorber (rad/s2) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s2"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="a_y_tip" valueReference="17" description="Absolute vertical acceleration of the tip, from its drop as the strip bends at constant length, under the current F_absorber, M_absorber and a_g (m/s2) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="y_tip" valueReference="18" description="Vertical displacement of the tip, up positive: its drop -1/2 integral of (dw/dy)^2 dy as the strip bends (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="base_shear" valueReference="16" description="Base shear: horizontal force of the strip on its clamp, r^T (K x + C v) (N) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="length" valueReference="100" description="Free length of the strip from the clamp to the tip (m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.001" max="1000" start="0.78"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="width" valueReference="101" description="Width of the strip (m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.0001" max="100" start="0.05"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="thickness" valueReference="102" description="Thickness of the strip in the sway direction (m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="0.00001" max="100" start="0.003"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="youngs_modulus" valueReference="103" description="Young&apos;s modulus of the strip (Pa)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="Pa" min="1000" max="10000000000000" start="200000000000"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="density" valueReference="104" description="Density of the strip (kg/m3)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg/m3" min="1" max="100000" start="7850"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="elements" valueReference="0" description="Number of Euler-Bernoulli beam elements" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="200" start="8"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="tip_mass" valueReference="105" description="Mass at the tip other than the absorber: 4.570 kg puts the lab strip at 0.585 Hz with the empty 0.1 kg absorber on it, its weight softening the strip (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000000" start="4.57"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="tip_rotary_inertia" valueReference="106" description="Rotary inertia of the tip mass about the tip; keep it well above the absorber&apos;s about the tip (kg.m2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg.m2" min="0" max="1000000000" start="0.02"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="damping_ratio" valueReference="107" description="Modal damping ratio, the same in every mode (1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="0.99" start="0.001"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="gravity" valueReference="109" description="Gravity along the upright strip: the weight above each section softens its bending (P-delta); 0 leaves bending alone (m/s2)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m/s2" min="0" max="100" start="9.80665"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="carried_mass" valueReference="110" description="Mass of the absorber riding on the tip: its weight loads the strip, its inertia comes back through F_absorber and M_absorber (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0" max="1000000000" start="0.1"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="initial_tip_displacement" valueReference="108" description="Released from rest in the first mode with the tip here, for free-decay tests (m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-100" max="100" start="0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="4" dependencies="2 3"/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
      <Unknown index="7" dependencies=""/>
      <Unknown index="8" dependencies=""/>
      <Unknown index="9" dependencies="2 3"/>
      <Unknown index="10" dependencies="1 2 3"/>
      <Unknown index="11" dependencies=""/>
      <Unknown index="12" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
      <Unknown index="7"/>
      <Unknown index="8"/>
      <Unknown index="9"/>
      <Unknown index="10"/>
      <Unknown index="11"/>
      <Unknown index="12"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
