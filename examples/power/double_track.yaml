# A 40 km double-track 3 kV line: two substations, a paralleling post, a storage and three trains.
# A snapshot is a scenario's power_supply section (the same schema, docs/scenario.md) plus
# the tracks it spans and the trains at that instant (docs/power.md, "Snapshot format").
nominal_voltage_v: 3000
tracks:
  - {id: track1, length_m: 40000}
  - {id: track2, length_m: 40000}
power_supply:
  max_voltage_v: 3900
  min_voltage_v: 2000
  conductors:
    - {track: track1, catenary_resistance_ohm_per_km: 0.034, rail_resistance_ohm_per_km: 0.011}
    - {track: track2, catenary_resistance_ohm_per_km: 0.034, rail_resistance_ohm_per_km: 0.011}
  substations:
    - {id: SSE1, chainage_m: 0, tracks: [track1, track2], no_load_voltage_v: 3600,
       internal_resistance_ohm: 0.08, type: diode}
    - {id: SSE2, chainage_m: 40000, tracks: [track1, track2], no_load_voltage_v: 3600,
       internal_resistance_ohm: 0.08}
  paralleling_posts:
    - {id: PP1, chainage_m: 10000, tracks: [track1, track2]}
    - {id: PP2, chainage_m: 30000, tracks: [track1, track2]}
  storage:
    - {id: ESS1, chainage_m: 20000, tracks: [track1], technology: thevenin,
       open_circuit_voltage_v: 3650, series_resistance_ohm: 0.05}
trains:
  - {id: R1, track: track1, chainage_m: 5000, power_w: 4.0e6}
  - {id: R2, track: track2, chainage_m: 25000, power_w: -3.0e6}
  - {id: R3, track: track1, chainage_m: 33000, power_w: 6.0e6}
