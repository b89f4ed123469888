# Seed 001 (Abdullaev et al. 2024), Table 2, "innovative traction transmission":
# Stadler KISS (ESh2) electric train, 236 t, braking ratio 0.65, -10 permille descent,
# emergency braking 160 -> 0 km/h in 10 km/h intervals. Friction and resistance are
# Table 2's own printed columns (phi_kh, w_os), evaluated at each interval's upper speed.
# Printed actual braking distance: 643.29 m (preparation not included in the paper).
name: Abdullaev et al. (2024) Table 2, innovative transmission (1+gamma = 1.041)
method: interval
mass_t: 236
rotating_mass_factor: 1.041
braking_ratio: 0.65
gradient_permille: -10
from_kmh: 160
to_kmh: 0
step_kmh: 10
evaluate_at: upper
brake_type: electropneumatic
include_preparation: false
friction:
  table: [[0, 0.36], [10, 0.338], [20, 0.322], [30, 0.308], [40, 0.297], [50, 0.288],
          [60, 0.28], [70, 0.273], [80, 0.267], [90, 0.261], [100, 0.257], [110, 0.252],
          [120, 0.249], [130, 0.245], [140, 0.242], [150, 0.24], [160, 0.237]]
resistance:
  table: [[0, 1.24], [10, 1.466], [20, 1.746], [30, 2.080], [40, 2.467], [50, 2.907],
          [60, 3.401], [70, 3.948], [80, 4.548], [90, 5.202], [100, 5.91], [110, 6.670],
          [120, 7.484], [130, 8.352], [140, 9.273], [150, 10.247], [160, 11.275]]
plot:
  rotating_mass_factors: [1.084]
