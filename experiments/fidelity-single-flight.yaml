# Fidelity gap, the first thing to open: ONE initial heading, the reference and "both", flown on
# the point-mass model and on the JSBSim aircraft (ideal and propeller), time histories at 5 Hz.
#   harness run experiments/fidelity-single-flight.yaml     (about half a minute, then report.html)
# The report overlays the three time histories (track, altitude, airspeed and command, heading
# and command, bank, power) of the pair with the worst mean-power gap.
name: fidelity-single-flight
description: >-
  One heading (45 deg), reference and both, a = 0.25, omega = 2e-3 rad/m (wavelength 3.1 km),
  dt = 10 s, t_f = 500 s: point-mass vs JSBSim ideal vs JSBSim propeller with 5 Hz histories.
models: [pointmass, jsbsim]
jsbsim: {variants: [ideal, propeller]}
atmosphere: {altitude_m: 0}
wind:
  type: sinusoidal
  mean_speed_mps: 9.5
  direction_deg: 90
  amplitude: 0.25
  wavenumber_rad_per_m: 2.0e-3
guidance:
  strategies: [reference, both]
  update_interval_s: 10
evaluation:
  updates: 50
  steps_per_update: 50
  initial_headings_deg: [45]
history: {enabled: true, rate_hz: 5}
