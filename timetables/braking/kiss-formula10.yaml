# The seed 001 train with the paper's own formulas throughout: friction eq. (8),
# resistance eq. (10) with 14.7 t cars, preparation time eq. (8) for electropneumatic
# brakes, xi = 127/(1+gamma). Not what Table 2 prints (its w column is not eq. 10):
# see docs/validation.md. --plot draws both transmissions.
name: Stadler KISS 236 t, Abdullaev et al. (2024) formulas, 160 -> 0 km/h on -10 permille
method: interval
mass_t: 236
rotating_mass_factor: 1.084
braking_ratio: 0.65
gradient_permille: -10
from_kmh: 160
to_kmh: 0
step_kmh: 10
evaluate_at: upper
brake_type: electropneumatic
auto_stop: false
include_preparation: true
friction: {formula: seed001}
resistance: {formula: seed001, car_mass_t: 14.7}
simulation: {time_step_s: 0.01}
plot:
  rotating_mass_factors: [1.041]
  min_kmh: 20
  step_kmh: 10
