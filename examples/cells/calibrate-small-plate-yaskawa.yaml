# The small-plate calibration (calibrate-small-plate.yaml) with the robot behind the Yaskawa HSES
# link: the virtual cell runs an emulated YRC1000 on 127.0.0.1:10040 (`world.controller`, the
# yrc-sim library) that drives the world's arm, and the yaskawa-hses plugin talks to it over UDP
# exactly as it would to a real controller (docs/yaskawa.md). Try:
#   seamtrack calibrate examples/cells/calibrate-small-plate-yaskawa.yaml --out calibration
cell: virtual-small-plate-yaskawa

world:
  scene: cone-plate-small
  seed: 7
  noise: paper
  controller: { protocol: hses, port: 10040 }   # reply_delay_ms: 0 (simulated time), packet_loss: 0

robot:  { id: r1, plugin: yaskawa-hses, params: { host: 127.0.0.1, port: 10040 } }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: profile } }
detectors:
  - { id: cones, plugin: cone-plate, params: { plate: cone-plate-small } }
optimisers:
  - { id: lm, plugin: calibration-lm }

calibration:
  optimiser: lm
  plate_pose: [603, -2, 1, 0, 0, 0.5]
  holdout_poses: 4
