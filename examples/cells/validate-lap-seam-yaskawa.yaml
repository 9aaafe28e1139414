# The lap-seam validation cell (validate-lap-seam.yaml) with the robot behind the Yaskawa HSES
# link: an emulated YRC1000 on 127.0.0.1:10040 drives the world's arm (docs/yaskawa.md). The same
# head as calibrate-small-plate-yaskawa.yaml (seed 7), so its calibration applies. `seamtrack demo`
# runs it; by hand:
#   seamtrack validate lap-seam examples/cells/validate-lap-seam-yaskawa.yaml --calibration cal/calibration.json
cell: validate-lap-seam-yaskawa

world:
  scene: lap-joint
  seed: 7
  noise: paper
  scene_pose: [600, 0, 0, 0, 0, 0]
  controller: { protocol: hses, port: 10040 }

robot:  { id: r1, plugin: yaskawa-hses, params: { host: 127.0.0.1, port: 10040 } }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: image } }
detectors:
  - { id: edge, plugin: lap-seam, params: { thickness_mm: 2 } }
