<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="ShearBuilding" guid="{4bec80d3-119c-6ac6-30a1-2091424fd77c}" description="Linear n-storey shear building with modal damping, stepped exactly; ground acceleration and the absorber&apos;s roof force in, roof acceleration out (SI units)" generationTool="gsa 0.1.0" version="0.1.0" license="MIT OR Apache-2.0" variableNamingConvention="flat" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="ShearBuilding" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="true" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="N/m">
      <BaseUnit kg="1" s="-2"/>
      <DisplayUnit name="kN/m" factor="0.001"/>
    </Unit>
    <Unit name="kg">
      <BaseUnit kg="1"/>
      <DisplayUnit name="g" factor="1000"/>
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
    <ScalarVariable name="F_absorber" valueReference="2" description="Horizontal force of the absorber on the roof, held over the step (N)" causality="input" variability="continuous">
      <Real unit="N" displayUnit="kN" min="-1000000000000" max="1000000000000" start="0"/>
    </ScalarVariable>
    <!-- index 3 -->
    <ScalarVariable name="a_roof" valueReference="10" description="Absolute horizontal acceleration of the roof under the current F_absorber (m/s2) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2" displayUnit="g"/>
    </ScalarVariable>
    <!-- index 4 -->
    <ScalarVariable name="x_roof" valueReference="11" description="Roof displacement relative to the ground (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 5 -->
    <ScalarVariable name="v_roof" valueReference="12" description="Roof velocity relative to the ground (m/s) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <!-- index 6 -->
    <ScalarVariable name="base_shear" valueReference="13" description="Base shear: force of the structure on the ground, 1^T (K x + C v) (N) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="N" displayUnit="kN"/>
    </ScalarVariable>
    <!-- index 7 -->
    <ScalarVariable name="storeys" valueReference="0" description="Number of storeys n; floors above n are ignored" causality="parameter" variability="fixed" initial="exact">
      <Integer min="1" max="10" start="5"/>
    </ScalarVariable>
    <!-- index 8 -->
    <ScalarVariable name="damping_ratio" valueReference="120" description="Modal damping ratio, the same in every mode (1)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="1" min="0" max="0.99" start="0.01"/>
    </ScalarVariable>
    <!-- index 9 -->
    <ScalarVariable name="initial_roof_displacement" valueReference="121" description="Released from rest in the first mode with the roof here, for free-decay tests (m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="m" min="-100" max="100" start="0"/>
    </ScalarVariable>
    <!-- index 10 -->
    <ScalarVariable name="x_1" valueReference="20" description="Displacement of floor 1 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 11 -->
    <ScalarVariable name="x_2" valueReference="21" description="Displacement of floor 2 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 12 -->
    <ScalarVariable name="x_3" valueReference="22" description="Displacement of floor 3 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 13 -->
    <ScalarVariable name="x_4" valueReference="23" description="Displacement of floor 4 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 14 -->
    <ScalarVariable name="x_5" valueReference="24" description="Displacement of floor 5 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 15 -->
    <ScalarVariable name="x_6" valueReference="25" description="Displacement of floor 6 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 16 -->
    <ScalarVariable name="x_7" valueReference="26" description="Displacement of floor 7 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 17 -->
    <ScalarVariable name="x_8" valueReference="27" description="Displacement of floor 8 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 18 -->
    <ScalarVariable name="x_9" valueReference="28" description="Displacement of floor 9 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 19 -->
    <ScalarVariable name="x_10" valueReference="29" description="Displacement of floor 10 relative to the ground; 0 above the roof (m) Reads 0 until initialisation ends and the model is built." causality="output" variability="continuous" initial="calculated">
      <Real unit="m" displayUnit="mm"/>
    </ScalarVariable>
    <!-- index 20 -->
    <ScalarVariable name="m_1" valueReference="100" description="Mass of floor 1 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 21 -->
    <ScalarVariable name="m_2" valueReference="101" description="Mass of floor 2 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 22 -->
    <ScalarVariable name="m_3" valueReference="102" description="Mass of floor 3 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 23 -->
    <ScalarVariable name="m_4" valueReference="103" description="Mass of floor 4 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 24 -->
    <ScalarVariable name="m_5" valueReference="104" description="Mass of floor 5 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 25 -->
    <ScalarVariable name="m_6" valueReference="105" description="Mass of floor 6 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 26 -->
    <ScalarVariable name="m_7" valueReference="106" description="Mass of floor 7 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 27 -->
    <ScalarVariable name="m_8" valueReference="107" description="Mass of floor 8 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 28 -->
    <ScalarVariable name="m_9" valueReference="108" description="Mass of floor 9 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 29 -->
    <ScalarVariable name="m_10" valueReference="109" description="Mass of floor 10 (kg)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="kg" min="0.000001" max="1000000000000" start="2"/>
    </ScalarVariable>
    <!-- index 30 -->
    <ScalarVariable name="k_1" valueReference="110" description="Stiffness of storey 1, between floor 1 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
    <!-- index 31 -->
    <ScalarVariable name="k_2" valueReference="111" description="Stiffness of storey 2, between floor 2 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
    <!-- index 32 -->
    <ScalarVariable name="k_3" valueReference="112" description="Stiffness of storey 3, between floor 3 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
    <!-- index 33 -->
    <ScalarVariable name="k_4" valueReference="113" description="Stiffness of storey 4, between floor 4 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
    <!-- index 34 -->
    <ScalarVariable name="k_5" valueReference="114" description="Stiffness of storey 5, between floor 5 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
    <!-- index 35 -->
    <ScalarVariable name="k_6" valueReference="115" description="Stiffness of storey 6, between floor 6 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
    <!-- index 36 -->
    <ScalarVariable name="k_7" valueReference="116" description="Stiffness of storey 7, between floor 7 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
    <!-- index 37 -->
    <ScalarVariable name="k_8" valueReference="117" description="Stiffness of storey 8, between floor 8 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
    <!-- index 38 -->
    <ScalarVariable name="k_9" valueReference="118" description="Stiffness of storey 9, between floor 9 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
    <!-- index 39 -->
    <ScalarVariable name="k_10" valueReference="119" description="Stiffness of storey 10, between floor 10 and the one below (N/m)" causality="parameter" variability="fixed" initial="exact">
      <Real unit="N/m" min="0.000001" max="1000000000000000" start="2500"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="2"/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5" dependencies=""/>
      <Unknown index="6" dependencies=""/>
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
    </Outputs>
    <InitialUnknowns>
      <Unknown index="3"/>
      <Unknown index="4"/>
      <Unknown index="5"/>
      <Unknown index="6"/>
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
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
