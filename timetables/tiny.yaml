# tiny: two stations, two substations, two trains — for tests and the first run.
# Every number is made up but physically plausible for a 3 kV DC suburban line.
name: tiny
description: Two stations 10 km apart on double track, fed from both ends; one train each way.

simulation:
  start: "08:00"
  end: "08:20"
  step_s: 1.0

line:
  id: tiny
  name: Alpha – Beta
  length_m: 10000
  electrification: {system: dc, nominal_voltage_v: 3000}
  tracks:
    - {id: "1", direction: up}
    - {id: "2", direction: down}
  stations:
    - id: ALPHA
      name: Alpha
      chainage_m: 200
      turnback: true
      platforms:
        - {track: "1", stop_position_m: 400, length_m: 250}
        - {track: "2", stop_position_m: 200, length_m: 250}
    - id: BETA
      name: Beta
      chainage_m: 9800
      turnback: true
      platforms:
        - {track: "1", stop_position_m: 9800, length_m: 250}
        - {track: "2", stop_position_m: 9600, length_m: 250}
  gradients:
    - {from_m: 3000, to_m: 6000, gradient_permille: 8}
    - {from_m: 6000, to_m: 8000, gradient_permille: -5}
  curves:
    - {from_m: 4500, to_m: 5200, radius_m: 1200}
  speed_limits:
    - {from_m: 0, to_m: 10000, speed_kmh: 140}
    - {from_m: 4500, to_m: 5200, speed_kmh: 120, tracks: ["1", "2"]}
  signals: {block_length_m: 2000}
  crossovers:
    - {id: X1, chainage_m: 600, from_track: "1", to_track: "2"}

rolling_stock:
  emu:
    name: generic 4-car 3 kV EMU
    source: invented for tests; magnitudes from /shared/notes/train-dynamics.md (KISS class)
    tare_mass_t: 180
    load_mass_t: 20
    length_m: 105
    rotating_mass_factor: 1.08
    max_speed_kmh: 160
    davis: {a_n: 2400, b_n_per_m_per_s: 30, c_n_per_m_per_s2: 6.5}
    traction:
      effort: {speed_kmh: [0, 60, 100, 160], force_kn: [200, 200, 144, 90]}
      max_power_w: 4.0e6
      motored_weight_share: 0.5
    braking:
      electric:
        effort: {speed_kmh: [0, 10, 60, 160], force_kn: [0, 150, 150, 80]}
        max_power_w: 3.6e6
      pneumatic: {service_deceleration_m_per_s2: 0.9, emergency_deceleration_m_per_s2: 1.2}
      blending: electric_first
      service_deceleration_m_per_s2: 0.7
    adhesion: {model: curtius_kniffler}
    effort_time_constant_s: 1.0
    efficiency: {mechanical: 0.97, electrical: 0.92}
    auxiliary_power_w: 80000
    max_regen_voltage_v: 3900

power_supply:
  conductors:
    - {track: "1", catenary_resistance_ohm_per_km: 0.058, rail_resistance_ohm_per_km: 0.011}
    - {track: "2", catenary_resistance_ohm_per_km: 0.058, rail_resistance_ohm_per_km: 0.011}
  substations:
    - {id: SSE_A, chainage_m: 0, tracks: ["1", "2"], no_load_voltage_v: 3600,
       internal_resistance_ohm: 0.1, type: diode}
    - {id: SSE_B, chainage_m: 10000, tracks: ["1", "2"], no_load_voltage_v: 3600,
       internal_resistance_ohm: 0.1, type: diode}

timetable:
  services:
    - id: T101
      rolling_stock: emu
      route: [ALPHA, BETA]
      departure: "08:01"
      stops:
        - {station: ALPHA, departure: "08:01"}
        - {station: BETA, arrival: "08:06:30"}
    - id: T202
      rolling_stock: emu
      route: [BETA, ALPHA]
      departure: "08:02"
      stops:
        - {station: BETA, departure: "08:02"}
        - {station: ALPHA, arrival: "08:07:30"}
