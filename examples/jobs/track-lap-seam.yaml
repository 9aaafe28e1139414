# A lap-seam laser-welding job on the virtual cell examples/cells/track-lap-seam.yaml
# (docs/tracking.md):  seamtrack track examples/jobs/track-lap-seam.yaml
# 1. pre-scan the drawn seam and teach the weld path (taught-path.json / .csv),
# 2. put the welding laser's focus on the taught path,
# 3. weld the drawn seam again with real-time tracking from the look-ahead profiles.
job: track-lap-seam
cell: ../cells/track-lap-seam.yaml
calibration: nominal          # FILE from `seamtrack calibrate`, nominal (datasheet) or truth:
#   seamtrack calibrate examples/cells/calibrate-small-plate-wide.yaml --out cal   (the same head)
#   seamtrack track examples/jobs/track-lap-seam.yaml --calibration cal/calibration.json

seam:                         # as drawn, in the robot base frame (mm): the upper sheet's top edge
  from: [610, 0, 2]
  to: [890, 0, 2]
  normal: [0, 0, 1]           # the sheets' normal, towards the torch

speed_mm_s: 20                # welding speed
scan_speed_mm_s: 30           # pre-scan speed
tool: [-30, 0, 210, 0, 0, 0]  # the welding laser's focus as a TCP in the flange frame (X Y Z mm,
                              # Rx Ry Rz deg, from the controller's tool calibration): 30 mm
                              # behind the laser line of the head (sensor frame 210 mm along Z)
# focus_offset_mm: [-30, 0, 0]  # instead: the focus from the profilometer's calibrated range
                              # centre (sensor frame); see docs/tracking.md for why a TCP is better
work_angle_deg: 0             # the beam square to the sheets
travel_angle_deg: 0
run_in_mm: 40                 # the weld pass starts this far before the seam (look-ahead + 10)

teach: { step_mm: 1, smoothing_mm: 4, min_confidence: 0.5 }
tracker: { limit_mm: 5, window_mm: 4, max_slope: 0.2, grace_mm: 5, min_confidence: 0.5 }
# export: { position_variables: 20, points: 16 }   # to P020-P035 on a link with variables
