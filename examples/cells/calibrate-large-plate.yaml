# Calibrating the virtual cell's scanner on the large cone plate (docs/calibration.md). Try:
#   seamtrack calibrate examples/cells/calibrate-large-plate.yaml --out calibration
#   seamtrack history calibration
cell: virtual-large-plate

world:
  scene: cone-plate-large
  seed: 7
  noise: paper

robot:  { id: r1, plugin: simulated-robot }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: profile } }
detectors:
  - { id: cones, plugin: cone-plate, params: { plate: cone-plate-large } }
optimisers:
  - { id: lm, plugin: calibration-lm }                  # Ceres, the default
  - { id: powell, plugin: calibration-powell }          # the paper's algorithm, for comparison

calibration:
  optimiser: lm              # or powell
  plate_pose: [603, -2, 1, 0, 0, 0.5]  # roughly where the plate is (taught): required on a real cell
  distance_mm: 60            # the paper's -60 / 0 / +60 mm, clipped to the sensor's range
  tilt_deg: 10               # the paper's +-10 deg about X and Y of the plate
  speed_mm_s: 30
  holdout_poses: 4           # virtual cell only: extra poses for evaluation
