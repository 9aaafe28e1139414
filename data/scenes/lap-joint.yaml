# The lap joint of Arko & Jezersek (2022): two 300 x 100 x 2 mm carbon steel sheets, 280 mm of edge
# scanned. Copy this file for your own joint; framework/world/README.md lists every key.
#
# Scene frame: the upper sheet's edge runs along +X at y = 0 from x = 0 to 300. Lower sheet:
# y in [-overlap, 100 - overlap], z in [-2, 0]; upper sheet: y in [-100, 0], z in [gap, gap + 2];
# the table is z = -2.
seamtrack_scene: 1            # the format version; required
kind: lap-joint
name: lap-joint
description: two carbon steel sheets in a lap joint

sheets:
  size_mm: [300, 100]         # length along X (the edge), width along Y; both sheets
  thickness_mm: 2
  overlap_mm: 40              # how far the lower sheet reaches under the upper one
  gap_mm: 0                   # between the sheets

floor: true                   # the table at z = -thickness

scan:
  speed_mm_s: 30
  # Without `passes`: one pass along +X over the edge, (10, 0, gap + 2) to (290, 0, gap + 2),
  # looking down. Listing passes replaces that default:
  # passes:
  #   - {from: [10, 0, 2], to: [290, 0, 2], up: [0, 0, 1]}
