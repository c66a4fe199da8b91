<?xml version="1.0"?>
<!-- Power bookkeeping of the ideal propulsor: thrust power T V = shaft power = throttle P_max;
     energies integrated every frame (trapezoidal integrators). -->
<system name="power">
  <property value="1400"> propulsion/p-max-w </property>
  <channel name="ideal thrust">
    <fcs_function name="propulsion/ideal-power-w">
      <function> <product> <property>fcs/throttle-pos-norm[0]</property> <property>propulsion/p-max-w</property> </product> </function>
    </fcs_function>
    <fcs_function name="propulsion/ideal-thrust-n">
      <function> <quotient> <property>propulsion/ideal-power-w</property>
        <max> <value>5</value> <product> <property>velocities/vt-fps</property> <value>0.3048</value> </product> </max> </quotient> </function>
    </fcs_function>
    <pure_gain name="propulsion/ideal-thrust-lbs-calc">
      <input>propulsion/ideal-thrust-n</input>
      <gain>0.2248089430997105</gain>
      <output>propulsion/ideal-thrust-lbs</output>
    </pure_gain>
    <fcs_function name="propulsion/thrust-power-w">
      <function> <product> <property>propulsion/ideal-thrust-n</property> <property>velocities/vt-fps</property> <value>0.3048</value> </product> </function>
    </fcs_function>
    <pure_gain name="propulsion/shaft-power-w">
      <input>propulsion/ideal-power-w</input>
      <gain>1</gain>
    </pure_gain>
    <integrator name="propulsion/thrust-energy-j">
      <input>propulsion/thrust-power-w</input>
      <c1>1</c1>
    </integrator>
    <integrator name="propulsion/shaft-energy-j">
      <input>propulsion/shaft-power-w</input>
      <c1>1</c1>
    </integrator>
  </channel>
</system>
