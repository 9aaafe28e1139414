# The paper's lap-seam validation on the virtual cell (docs/seam.md). The head is the one of
# calibrate-small-plate.yaml (the same seed draws the same true sensor), so its calibration is
# "the calibration the cell has"; for welding, with the welding plan (+-30 deg, half turned; docs/seam.md):
#   seamtrack calibrate examples/cells/calibrate-small-plate-wide.yaml --out cal
#   seamtrack validate lap-seam examples/cells/validate-lap-seam.yaml --calibration cal/calibration.json
cell: validate-lap-seam

world:
  scene: lap-joint       # two 300 x 100 x 2 mm sheets, 280 mm of edge scanned
  seed: 7
  noise: paper
  scene_pose: [600, 0, 0, 0, 0, 0]

robot:  { id: r1, plugin: simulated-robot }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: image } }
detectors:
  - { id: edge, plugin: lap-seam, params: { thickness_mm: 2 } }
