# The paper's Fig. Psi_0: is a 5 deg sampling of the initial heading enough? The paper compares
# the benefit of the "both" strategy over frequency for heading steps of 1, 5 and 10 deg and
# concludes that 5 deg matches 1 deg while 10 deg does not.
# The heading step is swept as a scalar of the {start, stop, step} range; each sweep point
# flies its own set of headings (360, 72 or 36 flights per strategy).
# Flights: 3 x 13 points, 2 strategies: 2 x 13 x (360 + 72 + 36) = 12 168 (point-mass).
name: paper-heading-sampling
description: >-
  Fig. Psi_0 of the paper: benefit of the 'both' strategy vs spatial frequency for initial
  heading steps of 1, 5 and 10 deg (dt = 10 s, a = 0.25).
models: [pointmass]
wind:
  type: sinusoidal
  mean_speed_mps: 9.5
  direction_deg: 90
  amplitude: 0.25
guidance:
  strategies: [reference, both]
  update_interval_s: 10
evaluation:
  updates: 50
  steps_per_update: 50
  initial_headings_deg: {start: 0, stop: 360, step: 5}
sweep:
  evaluation.initial_headings_deg.step: [1, 5, 10]
  wind.wavenumber_rad_per_m: {logspace: [3.0e-4, 6.3e-2, 13]}
