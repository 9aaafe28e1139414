# The virtual cell with the v-groove-pipe scene (data/scenes/v-groove-pipe.yaml). Try:
#   seamtrack check examples/cells/virtual-v-groove-pipe.yaml
#   seamtrack scan examples/cells/virtual-v-groove-pipe.yaml --out scan-v-groove-pipe --calibration truth
cell: virtual-v-groove-pipe

world:
  scene: v-groove-pipe   # cone-plate-small | cone-plate-large | lap-joint | v-groove-pipe | a file
  seed: 7
  noise: paper           # none | paper (docs/virtual-cell.md)
  scene_pose: [600, 0, 0, 0, 0, 0]   # the scene frame in the robot base: X, Y, Z mm; Rx, Ry, Rz deg

robot:  { id: r1, plugin: simulated-robot }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: image } }
