# The KISS of the 3 kV suburban scenario (timetables/kiss-3kv.yaml), emergency-braked from
# its top speed on seed 001's -10 permille test descent. Mass (206 t + 30 t load),
# 1+gamma and the Davis running resistance come from the scenario's rolling stock 'kiss';
# block friction, braking ratio and brake type are seed 001's.
name: KISS (kiss-3kv scenario rolling stock), 160 -> 0 km/h on -10 permille
method: simulation
rolling_stock: {scenario: ../kiss-3kv.yaml, id: kiss}
braking_ratio: 0.65
gradient_permille: -10
from_kmh: 160
to_kmh: 0
step_kmh: 10
brake_type: electropneumatic
include_preparation: true
friction: {formula: seed001}
plot:
  rotating_mass_factors: [1.041]
