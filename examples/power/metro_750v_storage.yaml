# A 750 V metro line (the shape of timetables/metro-750v.yaml): 20.5 km double track, nine
# diode substations (one of them reversible with an inverter threshold), a converter
# supercapacitor and a passive battery, and four trains, two of them on their own
# limitation table. Values are estimates (see the scenario file).
nominal_voltage_v: 750
max_voltage_v: 1000
min_voltage_v: 500
zero_power_voltage_v: 400
conductors:
  - {id: track1, length_m: 20500, catenary_ohm_per_km: 0.02, rail_ohm_per_km: 0.018}
  - {id: track2, length_m: 20500, catenary_ohm_per_km: 0.02, rail_ohm_per_km: 0.018}
substations:
  - {id: SS01, position_m: 200, conductors: [track1, track2], no_load_voltage_v: 825,
     internal_resistance_ohm: 0.03, max_current_a: 6000}
  - {id: SS02, position_m: 2700, conductors: [track1, track2], no_load_voltage_v: 825,
     internal_resistance_ohm: 0.03, max_current_a: 6000}
  - {id: SS03, position_m: 5200, conductors: [track1, track2], no_load_voltage_v: 825,
     internal_resistance_ohm: 0.03, max_current_a: 6000}
  - {id: SS04, position_m: 7700, conductors: [track1, track2], no_load_voltage_v: 825,
     internal_resistance_ohm: 0.03, max_current_a: 6000}
  - {id: SS05, position_m: 10200, conductors: [track1, track2], no_load_voltage_v: 825,
     internal_resistance_ohm: 0.03, max_current_a: 6000, reversible: true, inverter_voltage_v: 850}
  - {id: SS06, position_m: 12700, conductors: [track1, track2], no_load_voltage_v: 825,
     internal_resistance_ohm: 0.03, max_current_a: 6000}
  - {id: SS07, position_m: 15200, conductors: [track1, track2], no_load_voltage_v: 825,
     internal_resistance_ohm: 0.03, max_current_a: 6000}
  - {id: SS08, position_m: 17700, conductors: [track1, track2], no_load_voltage_v: 825,
     internal_resistance_ohm: 0.03, max_current_a: 6000}
  - {id: SS09, position_m: 20250, conductors: [track1, track2], no_load_voltage_v: 825,
     internal_resistance_ohm: 0.03, max_current_a: 6000}
storage:
  - {id: SC01, position_m: 11450, conductors: [track1, track2], model: supercapacitor,
     capacity_kwh: 6.0, max_voltage_v: 900, series_resistance_ohm: 0.02, initial_soc: 0.5,
     soc_min: 0.25, efficiency: 0.95, control: converter, charge_above_v: 850,
     discharge_below_v: 760, max_charge_power_w: 1.5e6, max_discharge_power_w: 1.5e6,
     max_charge_current_a: 2000, max_discharge_current_a: 2000}
  - id: BAT01
    position_m: 6450
    conductors: [track1, track2]
    model: battery
    capacity_kwh: 200
    ocv_table:
      - {soc: 0.0, voltage_v: 700}
      - {soc: 0.1, voltage_v: 760}
      - {soc: 0.3, voltage_v: 795}
      - {soc: 0.5, voltage_v: 810}
      - {soc: 0.7, voltage_v: 822}
      - {soc: 0.9, voltage_v: 840}
      - {soc: 1.0, voltage_v: 870}
    series_resistance_ohm: 0.03
    parallel_resistance_ohm: 500
    efficiency: 0.92
    initial_soc: 0.6
    soc_min: 0.1
    soc_max: 0.9
    max_charge_power_w: 1.0e6
    max_discharge_power_w: 1.0e6
    max_charge_current_a: 1500
    max_discharge_current_a: 1500
trains:
  - {id: M1, conductor: track1, position_m: 3000, power_w: 2.5e6,
     traction_current_limitation: {voltage_v: [500, 600, 675], power_fraction: [0.0, 0.5, 1.0]}}
  - {id: M2, conductor: track1, position_m: 11000, power_w: -2.0e6}
  - {id: M3, conductor: track2, position_m: 11800, power_w: 3.0e6,
     traction_current_limitation: {voltage_v: [500, 600, 675], power_fraction: [0.0, 0.5, 1.0]}}
  - {id: M4, conductor: track2, position_m: 18000, power_w: -1.5e6}
