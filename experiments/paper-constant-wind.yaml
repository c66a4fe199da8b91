# The paper's sentence "Even in a constant wind field, the strategies ... perform better than
# the constant airspeed reference trajectory." In a uniform steady wind the projected-power
# gradients vanish at V* (no wind gradient), so a faithful implementation gives exactly the
# reference's power: every benefit is 0 (up to the dead band). This experiment checks it.
# Flights: 4 strategies x 72 headings = 288 (point-mass).
name: paper-constant-wind
description: >-
  Constant wind 9.5 m/s toward east (no gradient): every strategy must equal the reference
  (benefit 0), contrary to the paper's claim of a benefit in constant wind.
models: [pointmass]
wind:
  type: constant
  speed_mps: 9.5
  direction_deg: 90          # air moving toward east
guidance:
  strategies: [reference, airspeed, heading, both]
  update_interval_s: 10
evaluation:
  updates: 50
  steps_per_update: 50
  initial_headings_deg: {start: 0, stop: 360, step: 5}
