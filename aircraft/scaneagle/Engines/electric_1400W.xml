<?xml version="1.0"?>
<!-- 1400 W electric motor (vehicle.yaml p_max_w; the plant checks this value at load). -->
<electric_engine name="electric_1400W">
  <power unit="WATTS"> 1400.0 </power>
</electric_engine>
