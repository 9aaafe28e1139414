# An adaptive multilayer welding job (docs/welding.md) on the virtual cell
# examples/cells/weld-pipe.yaml: the paper's pipe to cast adapter, five layers, the travel speed
# adapted per 45° section to the measured groove for constant fill, each layer's start shifted by
# one section, then inspected by the same scanner.
#   seamtrack weld examples/jobs/weld-pipe.yaml --out weld --json weld.json
#   seamtrack weld examples/jobs/weld-pipe.yaml --out weld --resume   (after an interruption)
job: weld-pipe
cell: ../cells/weld-pipe.yaml
calibration: truth            # FILE from `seamtrack calibrate`, nominal (datasheet) or truth

pipe:
  pose: [600, 0, 0, 0, 0, 0]  # its frame in the robot base: X along the axis, the groove at x = 0
  outer_diameter_mm: 200
  wall_mm: 10

sections: 8                   # around the circumference: the plan adapts per section
layers: 5                     # the cap included
cap: { height_mm: 1.0, overhang_mm: 1.0 }

process:                      # MAG, 1.2 mm wire (the planner's rules: docs/welding.md)
  wire_diameter_mm: 1.2
  wire_feed_m_min: 6.0
  deposition_efficiency: 0.95
  min_travel_mm_s: 3.0
  max_travel_mm_s: 12.0
  voltage_v: 24
  current_a: 220
  arc_efficiency: 0.8
  min_heat_input_kj_mm: 0.3
  max_heat_input_kj_mm: 2.5
  max_bead_width_mm: 18       # weaving: one bead per layer, as in the paper
  overlap_mm: 15
  start_shift_deg: 45

torch: [0, 0, 300, 0, 0, 0]   # the torch TCP in the flange frame (X Y Z mm, Rx Ry Rz deg)
# The whole circumference: with the cell's positioner, one turn of the pipe under the still head;
# without one (or with positioner: false), passes_per_section tangent passes of the robot.
scan: { speed_mm_s: 50, passes_per_section: 3, positioner: true }
variables: 40                 # per section: the torch pose to P040-P047, its speed to R040-R047

inspection: { level: B, tolerance_mm: 0.5 }   # ISO 5817 level; the target geometry's tolerance
virtual_process: { scatter_pct: 1.0 }        # the virtual power source's bead-area scatter
