# The small calibration plate of Arko & Jezersek (2022), dirty: a copy of cone-plate-small.yaml with
# 5 % of its regular holes corrupted, for the calibration's robustness test ("with 5 % of the cones
# corrupted (dirt: a plugged hole, a burr), it still converges, names the rejected points").
# round(0.05 x 434 regular holes) = 22 defects drawn by seed 3: 11 plugged (flat top surface, no
# cone), 11 burrs (the cone moved 0.3 mm sideways, the reference centre stays nominal). The three
# large holes are never corrupted. ConePlate::holes() tells which hole has which defect.
#
# Plate (reference) frame: origin at the centre of the origin large hole on the top surface, +X
# toward the second large hole, +Y toward the third, Z up; top surface z = 0, body z in [-15, 0].
seamtrack_scene: 1            # the format version; required
kind: cone-plate
name: cone-plate-small-dirty
description: small reference plate, aluminium EN AW-2007, milled and sandblasted

plate:
  size_mm: [100, 80]          # along X, along Y; centred on the grid's centre
  thickness_mm: 15
  raster_mm: 4                # hole pitch along X and Y
  hole_count: [23, 19]        # columns along X, rows along Y: 437 holes
  cone_angle_deg: 120         # included angle of every cone (2 beta)
  hole_diameter_mm: 2.5       # opening at the top surface
  large_hole_diameter_mm: 4   # the three frame holes
  bore_diameter_mm: 0         # pilot bore below each cone, through the plate; 0: none
  origin_hole: [11, 9]        # grid index (column, row) of the origin hole; default: the centre
  x_offset: 3                 # the second large hole: 3 columns toward +X
  y_offset: 2                 # the third large hole: 2 rows toward +Y

floor: true                   # the table at z = -thickness, beyond the plate too

defects:
  # Explicit defects would be listed here, e.g.
  # holes:
  #   - {hole: [3, 4], kind: plugged}
  #   - {hole: [5, 6], kind: burr, offset_mm: [0.3, -0.1]}
  random: {fraction: 0.05, seed: 3, burr_offset_mm: 0.3}   # 22 of the 434 regular holes

scan:
  speed_mm_s: 30
  # Without `passes`: one pass along +X through y = 0 across the whole plate (5 mm beyond each
  # edge), at the working point on the top surface. Listing passes replaces that default:
  # passes:
  #   - {from: [-55, 0, 0], to: [55, 0, 0], up: [0, 0, 1]}
  #   - {from: [-55, 8, 0], to: [55, 8, 0], up: [0, 0, 1], speed_mm_s: 20}
