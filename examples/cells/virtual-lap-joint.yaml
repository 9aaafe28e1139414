# The virtual cell with the lap-joint scene (data/scenes/lap-joint.yaml). Try:
#   seamtrack check examples/cells/virtual-lap-joint.yaml
#   seamtrack scan examples/cells/virtual-lap-joint.yaml --out scan-lap-joint --calibration truth
cell: virtual-lap-joint

world:
  scene: lap-joint   # cone-plate-small | cone-plate-large | lap-joint | v-groove-pipe | a file
  seed: 7
  noise: paper           # none | paper (docs/virtual-cell.md)
  scene_pose: [600, 0, 0, 0, 0, 0]   # the scene frame in the robot base: X, Y, Z mm; Rx, Ry, Rz deg

robot:  { id: r1, plugin: simulated-robot }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: image } }
