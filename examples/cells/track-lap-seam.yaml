# A lap joint that is not where the drawing says (docs/tracking.md): 1.5 mm to the side, 0.8 mm
# higher and turned by 0.4° about the vertical, so the real edge drifts 3.5 mm from the drawn one
# over its 280 mm. The head is the one of calibrate-small-plate.yaml (seed 7), so
#   seamtrack calibrate examples/cells/calibrate-small-plate.yaml --out cal
# gives this cell's calibration. Run it with examples/jobs/track-lap-seam.yaml.
cell: track-lap-seam

world:
  scene: lap-joint
  seed: 7
  noise: paper
  scene_pose: [600, 1.5, 0.8, 0, 0, 0.4]

robot:  { id: r1, plugin: simulated-robot }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: image } }
detectors:
  - { id: edge, plugin: lap-seam, params: { thickness_mm: 2 } }
