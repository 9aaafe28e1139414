# The real `laser-profilometer` plugin on the virtual cell (docs/profilometer.md): Aravis against
# the in-process fake GigE Vision camera on 127.0.0.1 (frames rendered by the virtual cell), the
# simulated laser head (its firmware emulated) over CAN on a socketpair, and the simulated trigger
# line on the world's clock. Try:
#   seamtrack scan examples/cells/virtual-profilometer.yaml --out scan-profilometer --calibration truth
#   seamtrack calibrate examples/cells/virtual-profilometer.yaml --out calibration
# On a real cell: camera: <Aravis device ID or IP>, can: socketcan:can0 (or slcan:/dev/ttyACM0),
# trigger: gpiod with gpio_chip, trigger_out and trigger_in.
cell: virtual-profilometer

world:
  scene: cone-plate-small
  seed: 7
  noise: paper

robot:  { id: r1, plugin: simulated-robot }
sensor:
  id: head
  plugin: laser-profilometer
  params:
    camera: fake          # an Aravis device ID or IP address on a real cell
    can: simulated        # socketcan:can0 | slcan:/dev/ttyACM0
    trigger: simulated    # gpiod (gpio_chip, trigger_out, trigger_in)
    capture: ""           # a pcap file of the CAN traffic, for Wireshark
detectors:
  - { id: cones, plugin: cone-plate, params: { plate: cone-plate-small } }
optimisers:
  - { id: lm, plugin: calibration-lm }

calibration:
  optimiser: lm
  plate_pose: [603, -2, 1, 0, 0, 0.5]
  distance_mm: 60
  tilt_deg: 10
  speed_mm_s: 30
  holdout_poses: 4
