# ScanEagle-like UAV: the single source of the vehicle numbers.
# Read by harness.vehicle (point-mass model, guidance law) and by the JSBSim plant, which
# writes them into the aircraft's properties at start-up and checks what it cannot write.
# Numbers from the paper (Turkoglu, "Real-Time First Order Guidance Strategies ..."), section
# "Numerical Results"; span from the ScanEagle's published 3.1 m.
name: scaneagle-like
mass_kg: 20.0
wing_area_m2: 0.55
wing_span_m: 3.11
cd0: 0.03               # parasite drag coefficient
e_max: 12.0             # maximum lift-to-drag ratio; K = 1/(4 cd0 e_max^2)
p_max_w: 1400.0         # maximum power available (thrust x airspeed)
p_min_w: 0.0            # minimum power (the paper uses P_min but never gives it): no regeneration
v_max_mps: 41.0
cl_max: 1.5
cl_min: 0.0
bank_max_deg: 40.0
