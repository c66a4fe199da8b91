<?xml version="1.0"?>
<!-- Ideal propulsor: thrust along the airspeed vector with power = throttle * P_max, so
     T = throttle * P_max / V (V floored at 5 m/s). Frame WIND: +X is along the airspeed in
     JSBSim 1.3.3 (measured; the ball.xml comment says otherwise). propulsion/p-max-w is
     written by the plant from vehicle.yaml (p_max_w). -->
<external_reactions>
  <property>propulsion/ideal-thrust-lbs</property>
  <force name="ideal-thrust" frame="WIND">
    <function> <property>propulsion/ideal-thrust-lbs</property> </function>
    <location unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
    <direction> <x> 1 </x> <y> 0 </y> <z> 0 </z> </direction>
  </force>
</external_reactions>
