# The multilayer welding job of Arko & Jezersek (2022): a 200 mm pipe with a 10 mm wall, V-groove
# to a cast adapter, the root gap varying around the circumference. Copy this file for your own
# joint; framework/world/README.md lists every key.
#
# Scene frame: the axis is X, the pipe at x < 0, the adapter at x > 0, the groove centred on x = 0.
# phi is the angle about X: 0 at +Z, increasing toward +Y.
seamtrack_scene: 1            # the format version; required
kind: v-groove-pipe
name: v-groove-pipe-out-of-tolerance
description: "a groove out of tolerance, the root gap 0.5-7.5 mm (more than the speed limits can fill at constant fill)"

pipe:
  outer_diameter_mm: 200
  wall_mm: 10
  length_mm: 100              # of the pipe and of the adapter, each from x = 0

groove:
  included_angle_deg: 60      # both bevels together; each is 30 deg from the radial direction
  root_face_mm: 1             # the un-bevelled land at the inner wall
  gap_mm: 4                   # mean root gap; a backing ring closes it at the inner radius
  # gap(phi) = gap_mm + sum of amplitude_mm * cos(k * phi - phase_deg); `harmonics: []` for a
  # constant gap. Here 0.5 mm at phi = 180 deg to 7.5 mm at phi = 0: beyond the job's tolerance.
  harmonics:
    - {k: 1, amplitude_mm: 3.5, phase_deg: 0}
  mismatch_mm: 0              # hi-lo: the adapter's radii minus the pipe's

scan:
  speed_mm_s: 30
  # Without `passes`: eight passes, one per 45 deg section (phi = 0, 45, ..., 315), each 30 mm
  # tangent to the outer surface at x = 0, travelling toward increasing phi, up = radial; the laser
  # line then runs along X across the groove. Listing passes replaces that default:
  # passes:
  #   - {from: [0, -15, 100], to: [0, 15, 100], up: [0, 0, 1]}
