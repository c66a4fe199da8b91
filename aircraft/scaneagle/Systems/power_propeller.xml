<?xml version="1.0"?>
<!-- Power bookkeeping of the propeller variant: thrust power = propeller thrust x true
     airspeed (the paper's T V), shaft power = electric engine output (power-hp, no motor
     losses); energies integrated every frame (trapezoidal integrators). -->
<system name="power">
  <channel name="propeller power">
    <fcs_function name="propulsion/thrust-power-w">
      <function> <product> <property>propulsion/engine[0]/thrust-lbs</property> <value>4.4482216152605</value>
        <property>velocities/vt-fps</property> <value>0.3048</value> </product> </function>
    </fcs_function>
    <fcs_function name="propulsion/shaft-power-w">
      <function> <product> <property>propulsion/engine[0]/power-hp</property> <value>745.6998715822702</value> </product> </function>
    </fcs_function>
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
