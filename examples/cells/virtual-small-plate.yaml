# The virtual cell with the cone-plate-small scene (data/scenes/cone-plate-small.yaml). Try:
#   seamtrack check examples/cells/virtual-small-plate.yaml
#   seamtrack scan examples/cells/virtual-small-plate.yaml --out scan-cone-plate-small --calibration truth
cell: virtual-small-plate

world:
  scene: cone-plate-small   # cone-plate-small | cone-plate-large | lap-joint | v-groove-pipe | a file
  seed: 7
  noise: paper           # none | paper (docs/virtual-cell.md)
  scene_pose: [600, 0, 0, 0, 0, 0]   # the scene frame in the robot base: X, Y, Z mm; Rx, Ry, Rz deg

robot:  { id: r1, plugin: simulated-robot }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: image } }
