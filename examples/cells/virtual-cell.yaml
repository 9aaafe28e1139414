# The virtual cell: everything simulated, so it runs on any machine. `seamtrack demo` uses it.
# Check it with:  seamtrack check examples/cells/virtual-cell.yaml
cell: virtual-cell

robot:
  id: r1
  plugin: simulated-robot
  params:
    home: [600.0, 0.0, 300.0, 180.0, 0.0, 0.0]   # X, Y, Z mm; Rx, Ry, Rz deg (R = Rz*Ry*Rx)
    max_speed_mm_s: 250
    repeatability_mm: 0.02
    repeatability_deg: 0.002
    seed: 7

# Reserved for the virtual world (scenes, noise models); filled by the measurement-chain issue.
world: {}
