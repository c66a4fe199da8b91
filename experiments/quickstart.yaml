# Quick start: the paper's point-mass model, its sinusoidal wind, the four strategies.
# Seconds to run:  harness run experiments/quickstart.yaml
# 3 wavenumbers x 4 strategies x 12 initial headings = 144 flights of 20 updates (200 s).
name: quickstart
description: >-
  Smoke-sized version of the paper's Fig. RB1 (benefit vs spatial frequency, dt = 10 s) on the
  point-mass model: 3 spatial frequencies, 30 deg heading sampling, t_f = 20 dt.
models: [pointmass]
wind:
  type: sinusoidal
  mean_speed_mps: 9.5
  direction_deg: 90          # toward which the air moves: 90 = air moving east (the paper's Psi_w)
  amplitude: 0.25
guidance:
  strategies: [reference, airspeed, heading, both]
  update_interval_s: 10
evaluation:
  updates: 20
  steps_per_update: 50
  initial_headings_deg: {start: 0, stop: 360, step: 30}
sweep:
  wind.wavenumber_rad_per_m: [5.0e-4, 2.0e-3, 8.0e-3]
