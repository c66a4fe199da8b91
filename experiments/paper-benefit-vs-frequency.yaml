# The paper's Fig. RB1: relative benefit of the airspeed, heading and both strategies over the
# reference, versus the spatial frequency of the wind field, at dt = 10 s.
# Paper: 50 integration steps per dt, t_f = 50 dt, initial headings every 5 deg over [0, 360).
# The paper gives neither the range of spatial frequency nor the amplitude a: both are swept
# (26 log-spaced frequencies from 3.0e-4 to 6.3e-2 rad/m, i.e. wavelengths 21 km to 100 m,
# and a in {0.1, 0.25, 0.5}).
# Flights: 26 x 3 points x 4 strategies x 72 headings = 22 464 (point-mass).
name: paper-benefit-vs-frequency
description: >-
  Fig. RB1 of the paper at dt = 10 s: benefit vs spatial frequency omega_m for three amplitudes,
  point-mass model, ISA sea level, W_m0 = 9.5 m/s toward east.
models: [pointmass]
atmosphere: {altitude_m: 0}
wind:
  type: sinusoidal
  mean_speed_mps: 9.5
  direction_deg: 90
  amplitude: 0.25
guidance:
  strategies: [reference, airspeed, heading, both]
  update_interval_s: 10
evaluation:
  updates: 50
  steps_per_update: 50
  initial_headings_deg: {start: 0, stop: 360, step: 5}
sweep:
  wind.wavenumber_rad_per_m: {logspace: [3.0e-4, 6.3e-2, 26]}
  wind.amplitude: [0.1, 0.25, 0.5]
