# Companion of agitator_sliding.yaml (issue 15): weight to the bit against the surface
# slack-off while slide drilling the shipped horizontal well, with the agitator 246 m
# behind the bit off (0 kN) and on (40 kN at 5 Hz), with Mitchell's helical contact
# force (simulation.buckling helical_contact, the default) and without it (none).
# The autodriller holds each surface WOB; scripts/run_studies.py agitator_sliding runs
# this study too and sets it beside the static curve and the lock-up WOB.
description: sliding, bit WOB against surface WOB, agitator off/on, buckling on/off
base: ../horizontal_well.yaml
grid:
  operation.mode: [sliding]
  simulation.duration: [40]
  operation.wob_setpoint: ["40 kN", "80 kN", "120 kN", "160 kN", "200 kN"]
  string.agitator.frequency: [5]
  string.agitator.force_amplitude: ["0 kN", "40 kN"]
  simulation.buckling: [helical_contact, none]
output: ../../runs/agitator_sliding_slackoff
