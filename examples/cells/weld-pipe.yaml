# The virtual cell of the multilayer welding job examples/jobs/weld-pipe.yaml: the pipe of the
# paper's application (Ø200 mm, 10 mm wall, 60° V-groove, the root gap 1-3 mm around the
# circumference: data/scenes/v-groove-pipe-weld.yaml) on a positioner that turns it about its
# axis, the profilometer on the robot, the V-groove detector and the multilayer fill planner. The
# job scans the whole circumference in one turn of the positioner under the still head. Try:
#   seamtrack weld examples/jobs/weld-pipe.yaml --out weld
cell: weld-pipe

world:
  scene: v-groove-pipe-weld
  seed: 7
  noise: paper
  scene_pose: [600, 0, 0, 0, 0, 0]   # the pipe's frame in the robot base (the job's pipe.pose)

robot:  { id: r1, plugin: simulated-robot, params: { positioner: true } }   # the pipe rotator
sensor: { id: head, plugin: simulated-profilometer, params: { mode: image } }
detectors:
  - { id: groove, plugin: v-groove, params: { expected_bevel_deg: 30 } }
optimisers:
  - { id: fill, plugin: multilayer-fill }
