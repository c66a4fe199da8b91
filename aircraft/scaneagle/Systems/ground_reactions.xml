<?xml version="1.0"?>
<!-- Minimal ground contacts (JSBSim requires ground_reactions). The plant puts the terrain
     1000 m below the flight altitude, so any contact means a crash (health() reports it). -->
<ground_reactions>
  <contact type="STRUCTURE" name="NOSE">
    <location unit="M"> <x> -0.6 </x> <y> 0 </y> <z> 0.15 </z> </location>
    <static_friction> 0.8 </static_friction>
    <dynamic_friction> 0.5 </dynamic_friction>
    <spring_coeff unit="N/M"> 2000 </spring_coeff>
    <damping_coeff unit="N/M/SEC"> 200 </damping_coeff>
  </contact>
  <contact type="STRUCTURE" name="LEFT_WINGTIP">
    <location unit="M"> <x> 0.1 </x> <y> -1.55 </y> <z> 0 </z> </location>
    <static_friction> 0.8 </static_friction>
    <dynamic_friction> 0.5 </dynamic_friction>
    <spring_coeff unit="N/M"> 2000 </spring_coeff>
    <damping_coeff unit="N/M/SEC"> 200 </damping_coeff>
  </contact>
  <contact type="STRUCTURE" name="RIGHT_WINGTIP">
    <location unit="M"> <x> 0.1 </x> <y> 1.55 </y> <z> 0 </z> </location>
    <static_friction> 0.8 </static_friction>
    <dynamic_friction> 0.5 </dynamic_friction>
    <spring_coeff unit="N/M"> 2000 </spring_coeff>
    <damping_coeff unit="N/M/SEC"> 200 </damping_coeff>
  </contact>
</ground_reactions>
