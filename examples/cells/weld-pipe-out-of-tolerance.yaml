# The weld-pipe cell (weld-pipe.yaml) with a groove out of tolerance: the root gap runs from
# 0.5 mm to 7.5 mm around the pipe (data/scenes/v-groove-pipe-out-of-tolerance.yaml), more than
# the travel speed limits can fill at constant fill. The job is refused before welding:
#   seamtrack weld examples/jobs/weld-pipe-out-of-tolerance.yaml --out refused
cell: weld-pipe-out-of-tolerance

world:
  scene: v-groove-pipe-out-of-tolerance
  seed: 7
  noise: paper
  scene_pose: [600, 0, 0, 0, 0, 0]

robot:  { id: r1, plugin: simulated-robot }
sensor: { id: head, plugin: simulated-profilometer, params: { mode: image } }
detectors:
  - { id: groove, plugin: v-groove, params: { expected_bevel_deg: 30 } }
optimisers:
  - { id: fill, plugin: multilayer-fill }
