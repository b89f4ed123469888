# A 40 km double-track 3 kV line: two substations, a paralleling post, a storage and three trains.
nominal_voltage_v: 3000
max_voltage_v: 3900
min_voltage_v: 2000
conductors:
  - {id: track1, length_m: 40000, catenary_ohm_per_km: 0.034, rail_ohm_per_km: 0.011}
  - {id: track2, length_m: 40000, catenary_ohm_per_km: 0.034, rail_ohm_per_km: 0.011}
substations:
  - {id: SSE1, position_m: 0, conductors: [track1, track2], no_load_voltage_v: 3600,
     internal_resistance_ohm: 0.08, reversible: false}
  - {id: SSE2, position_m: 40000, conductors: [track1, track2], no_load_voltage_v: 3600,
     internal_resistance_ohm: 0.08}
paralleling_posts:
  - {id: PP1, position_m: 10000, conductors: [track1, track2]}
  - {id: PP2, position_m: 30000, conductors: [track1, track2]}
storage:
  - {id: ESS1, position_m: 20000, conductors: [track1], open_circuit_voltage_v: 3650, series_resistance_ohm: 0.05}
trains:
  - {id: R1, conductor: track1, position_m: 5000, power_w: 4.0e6}
  - {id: R2, conductor: track2, position_m: 25000, power_w: -3.0e6}
  - {id: R3, conductor: track1, position_m: 33000, power_w: 6.0e6}
