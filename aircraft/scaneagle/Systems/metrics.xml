<?xml version="1.0"?>
<!-- ScanEagle-like UAV: reference geometry. S and b must agree with vehicle.yaml
     (wing_area_m2, wing_span_m): the plant checks metrics/Sw-sqft and metrics/bw-ft at load.
     Mean chord c = S/b. Reference point, CG and AERORP coincide, so the aero moment
     coefficients are about the CG. -->
<metrics>
  <wingarea unit="M2"> 0.55 </wingarea>
  <wingspan unit="M"> 3.11 </wingspan>
  <chord unit="M"> 0.17685 </chord>
  <htailarea unit="M2"> 0.0 </htailarea>
  <htailarm unit="M"> 0.0 </htailarm>
  <vtailarea unit="M2"> 0.0 </vtailarea>
  <vtailarm unit="M"> 0.0 </vtailarm>
  <location name="AERORP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  <location name="EYEPOINT" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
  <location name="VRP" unit="M"> <x> 0 </x> <y> 0 </y> <z> 0 </z> </location>
</metrics>
