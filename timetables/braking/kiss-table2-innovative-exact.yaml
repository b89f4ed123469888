# Seed 001 Table 2, innovative transmission, computed the way the paper actually computed it
# (found by back-solving the printed distances, see docs/validation.md):
#  - friction: the formula 0.36 (v+150)/(2v+150) UNROUNDED at each interval's upper speed
#    (the printed phi column is this value truncated to 3 decimals);
#  - resistance: the printed w column at the upper speed (it is not eq. 10);
#  - xi = 122 (km/h)/h per N/kN: Table 1's rounded value, not 127/1.041.
# Reproduces every printed interval distance to 0.001 m and the total 643.286 m.
name: Abdullaev et al. (2024) Table 2, innovative transmission, as computed in the paper (xi = 122)
method: interval
mass_t: 236
rotating_mass_factor: 1.041
xi: 122
braking_ratio: 0.65
gradient_permille: -10
from_kmh: 160
to_kmh: 0
step_kmh: 10
evaluate_at: upper
brake_type: electropneumatic
include_preparation: false
friction: {formula: seed001}
resistance:
  table: [[0, 1.24], [10, 1.466], [20, 1.746], [30, 2.080], [40, 2.467], [50, 2.907],
          [60, 3.401], [70, 3.948], [80, 4.548], [90, 5.202], [100, 5.91], [110, 6.670],
          [120, 7.484], [130, 8.352], [140, 9.273], [150, 10.247], [160, 11.275]]
