# A cell manifest with three distinct mistakes; `seamtrack check` must report all three, each with
# its line and column, and exit 2. (tests/integration/cli_test.cpp checks the exact output.)
cell: three-mistakes

robot:
  id: r1
  plugin: simulated-robot
  params:
    max_speed_mm_s: 5000       # 1: above the maximum of 2000 mm/s
    seed: twelve               # 2: not an integer

detectrs: []                   # 3: unknown key; did you mean `detectors`?
