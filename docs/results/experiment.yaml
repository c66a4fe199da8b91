# Resolved experiment (every default filled in), written by the harness.
name: fidelity-benefit-vs-frequency
description: 'Fig. RB1 of the paper at dt = 10 s on the point-mass model and on JSBSim (ideal, propeller):
  benefit vs spatial frequency omega_m for three amplitudes, ISA sea level, W_m0 = 9.5 m/s toward east.'
models:
- pointmass
- jsbsim
atmosphere:
  altitude_m: 0.0
wind:
  type: sinusoidal
  mean_speed_mps: 9.5
  direction_deg: 90.0
  amplitude: 0.25
  amplitude_x: null
  amplitude_y: null
  wavenumber_rad_per_m: 0.001
guidance:
  strategies:
  - reference
  - airspeed
  - heading
  - both
  update_interval_s: 10.0
  step_fraction: 0.5
  dead_band: 0.0001
  max_airspeed_step_mps: 1.524
  max_heading_step_deg: 30.0
  min_airspeed_mps: 20.69
  max_airspeed_mps: 41.0
  min_heading_deg: null
  max_heading_deg: null
  adjust_from: state
  gradient: closed_form
  numerical_step: 1.0e-06
  q2d_guard: 1.0e-06
  sensing: perfect
  reference_airspeed_mps: null
  law: first_order
  params: {}
evaluation:
  updates: 50
  steps_per_update: 50
  initial_headings_deg:
    start: 0.0
    stop: 360.0
    step: 5.0
  start_position_m:
  - 0.0
  - 0.0
  altitude_band_m: 50.0
  start_phases: 1
  energy_budget: true
  bound: false
pointmass:
  characteristic_speed_mps: null
  tracking_gains_per_s:
    airspeed: 0.5
    heading: 0.5
    flight_path: 0.5
  gravity_mps2: 9.80665
  bank_limit: fixed
  cl_lim_frac: null
  bank_margin_deg: null
  heading_loop: first_order
  propeller_efficiency: none
jsbsim:
  variants:
  - ideal
  dt_s: 0.008333333333333333
  properties: {}
  aircraft: null
sensors:
  grade: typical
  seed: 0
  sample_rate_hz: 5.0
  airspeed:
    noise_mps: null
    bias_mps: null
    lag_s: null
  heading:
    noise_deg: null
    bias_deg: null
  flight_path:
    noise_deg: null
  gps:
    rate_hz: null
    position_noise_m: null
    velocity_noise_mps: null
    latency_s: null
  estimator:
    wind_window_s: 2.0
    gradient_window_s: 60.0
    gradient_prior_per_s: 0.01
    model_error_mps: 0.1
history:
  enabled: false
  rate_hz: 1.0
runner:
  workers: null
  scheduler: null
limits:
  max_sweep_points: 10000
  max_flights: 1000000
  max_updates_per_flight: 100000
  max_flight_steps: 100000000000
sweep:
  wind.wavenumber_rad_per_m:
    logspace:
    - 0.0003
    - 0.063
    - 26
  wind.amplitude:
  - 0.1
  - 0.25
  - 0.5
