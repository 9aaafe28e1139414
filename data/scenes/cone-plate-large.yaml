# The large calibration plate of Arko & Jezersek (2022): 210 x 185 x 20 mm, 13 x 11 countersink
# cones on a 15 mm raster, 90 deg cones of 8 mm, three 12 mm holes at the centre that fix the frame.
# Copy this file to describe your own plate; framework/world/README.md lists every key.
#
# Plate (reference) frame: origin at the centre of the origin large hole on the top surface, +X
# toward the second large hole, +Y toward the third, Z up; top surface z = 0, body z in [-20, 0].
seamtrack_scene: 1            # the format version; required
kind: cone-plate
name: cone-plate-large
description: large reference plate, aluminium EN AW-2007, milled and sandblasted

plate:
  size_mm: [210, 185]         # along X, along Y; centred on the grid's centre
  thickness_mm: 20
  raster_mm: 15               # hole pitch along X and Y
  hole_count: [13, 11]        # columns along X, rows along Y: 143 holes
  cone_angle_deg: 90          # included angle of every cone (2 beta)
  hole_diameter_mm: 8         # opening at the top surface
  large_hole_diameter_mm: 12  # the three frame holes
  bore_diameter_mm: 0         # pilot bore below each cone, through the plate; 0: none
  origin_hole: [6, 5]         # grid index (column, row) of the origin hole; default: the centre
  x_offset: 3                 # the second large hole: 3 columns toward +X
  y_offset: 2                 # the third large hole: 2 rows toward +Y

floor: true                   # the table at z = -thickness, beyond the plate too

scan:
  speed_mm_s: 30
  # Without `passes`: one pass along +X through y = 0 across the whole plate (5 mm beyond each
  # edge). Listing passes replaces that default:
  # passes:
  #   - {from: [-110, 0, 0], to: [110, 0, 0], up: [0, 0, 1]}
