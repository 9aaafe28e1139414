# The virtual cell: everything simulated, so it runs on any machine. `seamtrack demo` uses it.
# Check it with:  seamtrack check examples/cells/virtual-cell.yaml
cell: virtual-cell

# The virtual world (docs/virtual-cell.md): the scene, where it stands, the noise and the seed.
world:
  scene: cone-plate-small
  seed: 7
  noise: paper

robot:
  id: r1
  plugin: simulated-robot
  params:
    home: [600.0, 0.0, 300.0, 180.0, 0.0, 0.0]   # X, Y, Z mm; Rx, Ry, Rz deg (R = Rz*Ry*Rx)
    max_speed_mm_s: 250

sensor:
  id: head
  plugin: simulated-profilometer
  params: { mode: image }
