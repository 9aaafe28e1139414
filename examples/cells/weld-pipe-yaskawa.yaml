# The weld-pipe cell (weld-pipe.yaml) with the robot behind the Yaskawa HSES link: an emulated
# YRC1000 on 127.0.0.1:10040 drives the world's arm, and the job's torch poses and speeds go to its
# P and R variables over UDP as they would to a real controller (docs/yaskawa.md); its station S1
# is the positioner that turns the pipe under the head while it scans. The same head as
# calibrate-small-plate-yaskawa.yaml (seed 7). `seamtrack demo` runs the weld-pipe job on it.
cell: weld-pipe-yaskawa

world:
  scene: v-groove-pipe-weld
  seed: 7
  noise: paper
  scene_pose: [600, 0, 0, 0, 0, 0]
  controller: { protocol: hses, port: 10040, positioner: true }   # station S1 turns the pipe

robot:  { id: r1, plugin: yaskawa-hses, params: { host: 127.0.0.1, port: 10040, station: 1 } }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: image } }
detectors:
  - { id: groove, plugin: v-groove, params: { expected_bevel_deg: 30 } }
optimisers:
  - { id: fill, plugin: multilayer-fill }
