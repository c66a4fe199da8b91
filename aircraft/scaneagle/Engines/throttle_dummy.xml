<?xml version="1.0"?>
<!-- Zero-power engine of the ideal variant: it only gives JSBSim's trimmer a throttle
     (fcs/throttle-cmd-norm[0]); the thrust is the ideal external force. -->
<electric_engine name="throttle_dummy">
  <power unit="WATTS"> 0.0 </power>
</electric_engine>
