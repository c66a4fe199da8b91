# The paper's claim that "for a given spatial wind frequency, the relative benefits peak for a
# certain time update interval and would decrease for smaller or larger update intervals".
# Sweep the update interval dt at two spatial frequencies (wavelengths about 6.3 km and 1.3 km).
#
# Choice (the paper is silent): t_f = updates * dt, and we keep updates = 50 as in the paper's
# numerical results ("t_f = 50 dt"), so t_f grows with dt (100 s to 2000 s) and every flight
# makes the same number of guidance decisions. A fixed t_f instead needs updates = t_f / dt per
# point; a sweep is a cartesian product, so that takes one file per dt.
# Flights: 5 x 2 points x 4 strategies x 72 headings = 2 880 (point-mass).
name: paper-update-interval
description: >-
  Benefit vs guidance update interval dt in {2, 5, 10, 20, 40} s at two spatial frequencies,
  updates = 50 (t_f = 50 dt as in the paper), a = 0.25.
models: [pointmass]
wind:
  type: sinusoidal
  mean_speed_mps: 9.5
  direction_deg: 90
  amplitude: 0.25
guidance:
  strategies: [reference, airspeed, heading, both]
evaluation:
  updates: 50                # kept fixed: t_f = 50 dt changes with dt (see above)
  steps_per_update: 50
  initial_headings_deg: {start: 0, stop: 360, step: 5}
sweep:
  guidance.update_interval_s: [2, 5, 10, 20, 40]
  wind.wavenumber_rad_per_m: [1.0e-3, 5.0e-3]
