<?xml version="1.0"?>
<!-- Thruster of the zero-power dummy engine (thrust = input power = 0). -->
<direct name="none">
</direct>
