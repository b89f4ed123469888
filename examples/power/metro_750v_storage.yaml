# A 750 V metro line (the shape of timetables/metro-750v.yaml): 20.5 km double track, nine
# diode substations (one of them reversible with an inverter threshold), a converter
# supercapacitor and a passive battery, and four trains, two of them on their own
# limitation table. Values are estimates (see the scenario file).
nominal_voltage_v: 750
tracks:
  - {id: track1, length_m: 20500}
  - {id: track2, length_m: 20500}
power_supply:
  max_voltage_v: 1000
  min_voltage_v: 500
  zero_power_voltage_v: 400
  conductors:
    - {track: track1, catenary_resistance_ohm_per_km: 0.02, rail_resistance_ohm_per_km: 0.018}
    - {track: track2, catenary_resistance_ohm_per_km: 0.02, rail_resistance_ohm_per_km: 0.018}
  substations:
    - {id: SS01, chainage_m: 200, tracks: [track1, track2], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, current_limit_a: 6000}
    - {id: SS02, chainage_m: 2700, tracks: [track1, track2], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, current_limit_a: 6000}
    - {id: SS03, chainage_m: 5200, tracks: [track1, track2], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, current_limit_a: 6000}
    - {id: SS04, chainage_m: 7700, tracks: [track1, track2], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, current_limit_a: 6000}
    - {id: SS05, chainage_m: 10200, tracks: [track1, track2], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, current_limit_a: 6000, type: reversible,
       inverter_voltage_v: 850}
    - {id: SS06, chainage_m: 12700, tracks: [track1, track2], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, current_limit_a: 6000}
    - {id: SS07, chainage_m: 15200, tracks: [track1, track2], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, current_limit_a: 6000}
    - {id: SS08, chainage_m: 17700, tracks: [track1, track2], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, current_limit_a: 6000}
    - {id: SS09, chainage_m: 20250, tracks: [track1, track2], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, current_limit_a: 6000}
  storage:
    - id: SC01
      chainage_m: 11450
      tracks: [track1, track2]
      technology: supercapacitor
      capacity_kwh: 6.0
      rated_voltage_v: 900
      series_resistance_ohm: 0.02
      soc_initial: 0.5
      soc_min: 0.25
      soc_max: 1.0
      efficiency: 0.95
      control: {mode: converter, charge_above_v: 850, discharge_below_v: 760}
      max_power_w: 1.5e6
      max_current_a: 2000
    - id: BAT01
      chainage_m: 6450
      tracks: [track1, track2]
      technology: battery
      capacity_kwh: 200
      open_circuit_voltage:
        soc: [0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0]
        voltage_v: [700, 760, 795, 810, 822, 840, 870]
      series_resistance_ohm: 0.03
      parallel_resistance_ohm: 500
      efficiency: 0.92
      soc_initial: 0.6
      soc_min: 0.1
      soc_max: 0.9
      max_power_w: 1.0e6
      max_current_a: 1500
trains:
  - {id: M1, track: track1, chainage_m: 3000, power_w: 2.5e6,
     traction_current_limitation: {voltage_v: [500, 600, 675], power_fraction: [0.0, 0.5, 1.0]}}
  - {id: M2, track: track1, chainage_m: 11000, power_w: -2.0e6}
  - {id: M3, track: track2, chainage_m: 11800, power_w: 3.0e6,
     traction_current_limitation: {voltage_v: [500, 600, 675], power_fraction: [0.0, 0.5, 1.0]}}
  - {id: M4, track: track2, chainage_m: 18000, power_w: -1.5e6}
