# The paper's Fig. RB1 (benefit vs spatial frequency, dt = 10 s) on every model: the point-mass
# model and the JSBSim 6-DOF aircraft, ideal and propeller variants, then the fidelity-gap report.
#   harness run experiments/fidelity-benefit-vs-frequency.yaml [--scheduler tcp://HOST:8786]
# Flights: 26 frequencies x 3 amplitudes x 4 strategies x 72 headings = 22 464 per model variant,
# 67 392 in all; 44 928 JSBSim flights of 500 s at ~0.55 CPU-s each = ~7 CPU-hours (about 3.5 h
# on a 2-core machine, ~4 min on 100 cores: python -m harness.deploy, docs/scale-out.md),
# the point-mass part about a minute. The report's attribution re-flies the point-mass a few
# times: a few more minutes. Flown with variants [ideal] in 2 h 0 min on 2 cores (12 500 CPU-s):
# docs/fidelity-results.md.
# No time history (it would hold ~7 M rows); fly experiments/fidelity-single-flight.yaml for one.
name: fidelity-benefit-vs-frequency
description: >-
  Fig. RB1 of the paper at dt = 10 s on the point-mass model and on JSBSim (ideal, propeller):
  benefit vs spatial frequency omega_m for three amplitudes, ISA sea level, W_m0 = 9.5 m/s toward east.
models: [pointmass, jsbsim]
jsbsim: {variants: [ideal, propeller]}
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
  energy_budget: true
sweep:
  wind.wavenumber_rad_per_m: {logspace: [3.0e-4, 6.3e-2, 26]}
  wind.amplitude: [0.1, 0.25, 0.5]
