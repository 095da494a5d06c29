# Off-bottom stick-slip of the shipped rotary horizontal well (issue 11, item 6) with the
# threshold (Karnopp-type) wall-friction law of docs/theory/friction.md section 11.3 in
# both wellbore sections. threshold_speed 0.12 m/s is the 1.5 rad/s low-speed band of
# the field-validated Aarsnes & Shor (2018) model at the 6.25 in tool-joint contact
# radius (1.5 rad/s x 0.079 m = 0.12 m/s; the band edge is 14.4 rpm of the string at
# that radius, so the grid reaches below it: 10-25 rpm, then 30-120 rpm). Static
# friction stays 0.24 cased / 0.30 open; each case of cases: sets kinetic = ratio x
# static in both sections (ratio 0.6 ... 1.0) and runs at every surface rpm of the grid.
# 90 s with a 5 s ramp; the summary metrics are over the second half (45-90 s), after
# the start-up transient (the break-off and its ring-down take about 20 s).
# Run: python scripts/run_studies.py offbottom_stick_slip
description: off-bottom stick-slip map, surface rpm x kinetic/static ratio, threshold law
base: ../horizontal_well_rotary.yaml
grid:
  operation.mode: [rotating_off_bottom]
  simulation.duration: [90]
  operation.ramp_time: [5]
  wellbore.0.friction.law: [threshold]
  wellbore.0.friction.threshold_speed: [0.12]
  wellbore.1.friction.law: [threshold]
  wellbore.1.friction.threshold_speed: [0.12]
  operation.surface_rpm: [10, 15, 20, 25, 30, 45, 60, 90, 120]
cases:
  # ratio 0.6: kinetic 0.144 cased, 0.180 open
  - {wellbore.0.friction.kinetic: 0.144, wellbore.1.friction.kinetic: 0.18}
  # ratio 0.7
  - {wellbore.0.friction.kinetic: 0.168, wellbore.1.friction.kinetic: 0.21}
  # ratio 0.8
  - {wellbore.0.friction.kinetic: 0.192, wellbore.1.friction.kinetic: 0.24}
  # ratio 0.9
  - {wellbore.0.friction.kinetic: 0.216, wellbore.1.friction.kinetic: 0.27}
  # ratio 1.0: no drop from static to kinetic friction
  - {wellbore.0.friction.kinetic: 0.24, wellbore.1.friction.kinetic: 0.30}
output: ../../runs/offbottom_stick_slip
