# Contrast for offbottom_stick_slip.yaml: the same off-bottom rotation at the low-rpm,
# low-ratio corner of its map (kinetic/static 0.6) with the default `element` wall
# friction law instead of `threshold`. Run with: python scripts/run_studies.py
# offbottom_stick_slip (it runs this study too).
description: off-bottom rotation, element law, at the corner of offbottom_stick_slip
base: ../horizontal_well_rotary.yaml
grid:
  operation.mode: [rotating_off_bottom]
  simulation.duration: [90]
  operation.ramp_time: [5]
  operation.surface_rpm: [10, 20]
cases:
  # ratio 0.6: kinetic 0.144 cased, 0.180 open
  - {wellbore.0.friction.kinetic: 0.144, wellbore.1.friction.kinetic: 0.18}
output: ../../runs/offbottom_stick_slip_element
