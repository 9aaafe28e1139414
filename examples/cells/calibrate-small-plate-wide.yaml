# Calibrating the virtual cell's scanner on the small cone plate for welding: the paper's 15 poses,
# tilted +-30 deg instead of +-10, and half of them with the sensor turned 180 deg about the plate's
# normal (docs/calibration.md, "Turning the sensor"). The paper's plan fixes the scanner against
# the plate; a welding tool needs it fixed against the robot's flange, which the turned passes
# (for the hand-eye along the plate) and the wider tilts (along the view) do. Try:
#   seamtrack calibrate examples/cells/calibrate-small-plate-wide.yaml --out cal
#   seamtrack validate lap-seam examples/cells/validate-lap-seam.yaml --calibration cal/calibration.json
cell: virtual-small-plate-wide

world:
  scene: cone-plate-small
  seed: 7
  noise: paper

robot:  { id: r1, plugin: simulated-robot }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: profile } }
detectors:
  - { id: cones, plugin: cone-plate, params: { plate: cone-plate-small } }
optimisers:
  - { id: lm, plugin: calibration-lm }                  # Ceres, the default
  - { id: powell, plugin: calibration-powell }          # the paper's algorithm, for comparison

calibration:
  optimiser: lm              # or powell
  plate_pose: [603, -2, 1, 0, 0, 0.5]  # roughly where the plate is (taught): required on a real cell
  distance_mm: 60            # the paper's -60 / 0 / +60 mm, clipped to the sensor's range
  tilt_deg: 30               # the paper: +-10 deg about X and Y of the plate
  turned: true               # passes 2-3, 6-7, 10-11, 14-15 turned 180 deg (not in the paper)
  speed_mm_s: 30
  holdout_poses: 4           # virtual cell only: extra poses for evaluation
