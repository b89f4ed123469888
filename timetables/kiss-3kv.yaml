# KISS 3 kV: a suburban 3 kV DC line run by Stadler KISS double-deck EMUs.
#
# The train of seed 001 (Abdullaev et al., 2024: braking of a Stadler KISS, m = 236 t,
# 160 km/h, 1+γ = 1.084 with the existing transmission, braking ratio 0.65, a −10 ‰
# test gradient) on a FICTIONAL 48 km double-track suburban line with 10 stations,
# 3 kV DC, 5 substations ~12 km apart with paralleling posts midway. The −10 ‰ bank
# between K05 and K07 reproduces the seed's braking gradient. Sources: seed 001,
# train-dynamics.md (KISS data), dc-traction-power.md (3 kV practice); the rest says
# "estimate".
name: kiss-3kv
description: >-
  Fictional 48 km 3 kV DC suburban line, 10 stations, 5 substations + 4 paralleling
  posts; Stadler KISS (236 t, 160 km/h) every 30 min each way 06:00–23:00 plus
  short-turn peak extras to Castelverde: 84 trips.
simulation:
  start: "05:50"
  end: "23:50"          # the 23:00 departures arrive at 23:41
  step_s: 1.0

line:
  id: kiss-3kv
  name: Città Centrale – Marina suburban line (fictional)
  length_m: 48500         # estimate (brief: ~40–60 km)
  electrification: {system: dc, nominal_voltage_v: 3000}   # brief: 3 kV DC
  tracks:
    - {id: "1", direction: up, name: towards Marina}
    - {id: "2", direction: down, name: towards Città Centrale}
  stations:             # chainages: estimates, 4.1–5.8 km apart (suburban spacing)
    - {id: K01, name: Città Centrale (terminus), chainage_m: 400, turnback: true}
    - {id: K02, name: Porta Ovest, chainage_m: 4500}
    - {id: K03, name: San Marco, chainage_m: 9800}
    - {id: K04, name: Ponte Alto, chainage_m: 15000}
    - {id: K05, name: Villanova, chainage_m: 20200}
    - {id: K06, name: Castelverde (turnback for peak extras), chainage_m: 26000, turnback: true}
    - {id: K07, name: Monte Rosso, chainage_m: 31500}
    - {id: K08, name: Valle Bassa, chainage_m: 37000}
    - {id: K09, name: Borgo Fiume, chainage_m: 42600}
    - {id: K10, name: Marina (terminus), chainage_m: 48000, turnback: true}
  gradients:            # estimates; positive uphill towards Marina
    - {from_m: 5000, to_m: 9000, gradient_permille: 4.0}
    - {from_m: 9000, to_m: 14000, gradient_permille: -3.0}
    - {from_m: 21000, to_m: 26500, gradient_permille: 10.0}    # climb to Castelverde
    - {from_m: 26500, to_m: 31000, gradient_permille: -10.0}   # seed 001's −10 ‰ braking slope (towards Marina)
    - {from_m: 38000, to_m: 42000, gradient_permille: 6.0}
    - {from_m: 42000, to_m: 46000, gradient_permille: -4.0}
  curves:               # estimates
    - {from_m: 500, to_m: 1800, radius_m: 350}
    - {from_m: 33000, to_m: 35500, radius_m: 900}
  speed_limits:
    - {from_m: 0, to_m: 2000, speed_kmh: 60}        # estimate: city terminus throat
    - {from_m: 2000, to_m: 6000, speed_kmh: 120}    # estimate: urban section
    - {from_m: 6000, to_m: 44000, speed_kmh: 160}   # estimate = the KISS's 160 km/h (seed 001)
    - {from_m: 33000, to_m: 35500, speed_kmh: 120}  # estimate: 900 m curve
    - {from_m: 44000, to_m: 48500, speed_kmh: 100}    # estimate: approach to Marina
  signals:
    block_length_m: 1500   # estimate: conventional 3-aspect blocks
  crossovers:              # estimates: terminal throats and the Castelverde turnback
    - {id: X01_12, chainage_m: 900, from_track: "1", to_track: "2", speed_kmh: 40}
    - {id: X01_21, chainage_m: 1000, from_track: "2", to_track: "1", speed_kmh: 40}
    - {id: X06_12, chainage_m: 26300, from_track: "1", to_track: "2", speed_kmh: 60}
    - {id: X06_21, chainage_m: 26400, from_track: "2", to_track: "1", speed_kmh: 60}
    - {id: X10_12, chainage_m: 47500, from_track: "1", to_track: "2", speed_kmh: 40}
    - {id: X10_21, chainage_m: 47600, from_track: "2", to_track: "1", speed_kmh: 40}

rolling_stock:
  kiss:
    name: Stadler KISS double-deck EMU (seed 001's train)
    source: >-
      seed 001 (236 t, 160 km/h, 1+γ = 1.084, braking ratio 0.65, running resistance
      eq. 10); train-dynamics.md (KISS: 6-car 296 t, 6000 kW peak / 4000 kW continuous,
      1.1 m/s², 67.5–100 kN per motor bogie); scaling and the rest are estimates
    tare_mass_t: 206           # estimate: seed 001 gives only m = 236 t; split 206 t + 30 t
    load_mass_t: 30            # estimate: ~430 passengers × 70 kg; tare + load = 236 t (seed 001)
    length_m: 105              # estimate: 4-car KISS
    rotating_mass_factor: 1.084  # seed 001 Table 2, existing transmission
    max_speed_kmh: 160         # seed 001
    # Running resistance from seed 001 eq. 10, w' = 2.4 + 0.011 v + 0.00035 v² N/kN
    # (v km/h) × m·g = 236 t × 9.81 = 2315 kN, converted to v in m/s (×3.6, ×3.6²):
    # 30.4 kN at 160 km/h. (The seed's w'' term is for hauled 4-axle coaches: not used.)
    davis:
      a_n: 5556.4              # 2.4e-3 × 2315160
      b_n_per_m_per_s: 91.68   # 0.011e-3 × 3.6 × 2315160
      c_n_per_m_per_s2: 10.502 # 0.00035e-3 × 12.96 × 2315160
    traction:
      # 300 kN start = 4 motor bogies × 75 kN (notes: 67.5–100 kN per bogie; 4 of 8
      # bogies motored is an estimate) → (300 − 5.6)/(236 × 1.084) = 1.15 m/s² (notes
      # ~1.1). Power: the notes' 6-car 6000 kW peak scaled by mass, 6000 × 236/296
      # = 4.8 MW (estimate), reached at 57.6 km/h; above, effort = 4.8 MW / v.
      effort:
        speed_kmh: [0, 57.6, 80, 100, 120, 140, 160]
        force_kn: [300, 300, 216.0, 172.8, 144.0, 123.4, 108.0]
      max_power_w: 4.8e6
      motored_weight_share: 0.5   # estimate: 4 of 8 bogies motored
    braking:
      electric:                # estimate: 240 kN regenerative up to 54 km/h, 3.6 MW above, fading below 6 km/h
        effort:
          speed_kmh: [0, 6, 54, 80, 120, 160]
          force_kn: [0, 240, 240, 162, 108, 81]
        max_power_w: 3.6e6
      pneumatic:
        # Seed 001, braking ratio ϑ = 0.65: braking force 1000·φ·ϑ N/kN with φ ≈ 0.24–0.34
        # (Table 2) is 156–221 N/kN; the Table 2 stop, 160→0 km/h in 670.78 m on −10 ‰
        # with 1+γ = 1.084, is a mean 1.56 m/s² on the level by eq. 13 (running
        # resistance included). Emergency 1.5 m/s² for the friction brake alone.
        service_deceleration_m_per_s2: 1.0     # estimate: ~2/3 of emergency
        emergency_deceleration_m_per_s2: 1.5   # from seed 001 (see above)
      blending: electric_first
      service_deceleration_m_per_s2: 0.7       # estimate: suburban service braking
    adhesion: {model: curtius_kniffler, scale: 1.0}   # estimate: dry rail
    effort_time_constant_s: 1.0  # estimate
    efficiency: {mechanical: 0.97, electrical: 0.92}  # estimates (seed 001 is about the gear transmission's mass, not its efficiency)
    auxiliary_power_w: 150000    # estimate: HVAC of a double-deck 4-car set
    max_regen_voltage_v: 3900    # EN 50163 Umax2 for 3 kV (notes)
    traction_current_limitation:  # estimate: EN 50388 principle, breakpoints assumed
      voltage_v: [1800, 2200, 2700]
      power_fraction: [0.0, 0.4, 1.0]

power_supply:
  max_voltage_v: 3900   # EN 50163 Umax2 (notes)
  min_voltage_v: 2000   # EN 50163 Umin1 (notes)
  conductors:
    # 440 mm² catenary 0.042 Ω/km (notes; a suburban line's lighter equipment —
    # estimate), S60 rail pair 0.011 Ω/km per track (notes)
    - {track: "1", catenary_resistance_ohm_per_km: 0.042, rail_resistance_ohm_per_km: 0.011}
    - {track: "2", catenary_resistance_ohm_per_km: 0.042, rail_resistance_ohm_per_km: 0.011}
  # 3600 V no-load (notes: Italian 3 kV practice), 0.10 Ω (notes: 0.05–0.15 Ω),
  # diode rectifiers, 6 MW (notes: conversion groups 3–6 MW; 2 × 3 MW estimate).
  # Spacing 11.5–12 km (brief: every ~10–15 km); positions estimates.
  substations:
    - {id: SSE1, chainage_m: 500, tracks: ["1", "2"], no_load_voltage_v: 3600, internal_resistance_ohm: 0.10, power_rating_w: 6.0e6}
    - {id: SSE2, chainage_m: 12500, tracks: ["1", "2"], no_load_voltage_v: 3600, internal_resistance_ohm: 0.10, power_rating_w: 6.0e6}
    - {id: SSE3, chainage_m: 24500, tracks: ["1", "2"], no_load_voltage_v: 3600, internal_resistance_ohm: 0.10, power_rating_w: 6.0e6}
    - {id: SSE4, chainage_m: 36000, tracks: ["1", "2"], no_load_voltage_v: 3600, internal_resistance_ohm: 0.10, power_rating_w: 6.0e6}
    - {id: SSE5, chainage_m: 48000, tracks: ["1", "2"], no_load_voltage_v: 3600, internal_resistance_ohm: 0.10, power_rating_w: 6.0e6}
  paralleling_posts:    # midway between substations, solid ties (estimate)
    - {id: PP1, chainage_m: 6500, tracks: ["1", "2"]}
    - {id: PP2, chainage_m: 18500, tracks: ["1", "2"]}
    - {id: PP3, chainage_m: 30250, tracks: ["1", "2"]}
    - {id: PP4, chainage_m: 42000, tracks: ["1", "2"]}

timetable:
  # All-stations trains every 30 min from both ends 06:00–23:00, plus short-turn
  # extras K01 ↔ K06 in the peaks (every 30 min, halving the inner headway to 15 min).
  # Running times: each leg's minimum run (this KISS, these limits and gradients,
  # 0.7 m/s² planned braking) + 7 % (estimate), rounded up to 30 s; 60 s dwell
  # (estimate): 28.6 min of running, 41 min end to end. Numbering: R3001, R3003 …
  # towards Marina, R3000, R3002 … towards Città Centrale (number_step: 2).
  services:
    # all stations K01 → K10, every 30 min: 35 trips R3001 … R3069
    - id: R3001
      rolling_stock: kiss
      route: [K01, K02, K03, K04, K05, K06, K07, K08, K09, K10]
      departure: "06:00"
      stops:
        - {station: K01, departure: "06:00:00"}
        - {station: K02, arrival: "06:04:00", departure: "06:05:00"}
        - {station: K03, arrival: "06:08:30", departure: "06:09:30"}
        - {station: K04, arrival: "06:13:00", departure: "06:14:00"}
        - {station: K05, arrival: "06:17:30", departure: "06:18:30"}
        - {station: K06, arrival: "06:22:00", departure: "06:23:00"}
        - {station: K07, arrival: "06:26:30", departure: "06:27:30"}
        - {station: K08, arrival: "06:31:30", departure: "06:32:30"}
        - {station: K09, arrival: "06:36:00", departure: "06:37:00"}
        - {station: K10, arrival: "06:41:00"}
      repeat: {every_min: 30, until: "23:00", number_step: 2}
    # peak extra K01 → K06 (short turn), morning: 3 trips R3101 … R3105
    - id: R3101
      rolling_stock: kiss
      route: [K01, K02, K03, K04, K05, K06]
      departure: "07:15"
      stops:
        - {station: K01, departure: "07:15:00"}
        - {station: K02, arrival: "07:19:00", departure: "07:20:00"}
        - {station: K03, arrival: "07:23:30", departure: "07:24:30"}
        - {station: K04, arrival: "07:28:00", departure: "07:29:00"}
        - {station: K05, arrival: "07:32:30", departure: "07:33:30"}
        - {station: K06, arrival: "07:37:00"}
      repeat: {every_min: 30, until: "08:15", number_step: 2}
    # peak extra K01 → K06 (short turn), evening: 3 trips R3201 … R3205
    - id: R3201
      rolling_stock: kiss
      route: [K01, K02, K03, K04, K05, K06]
      departure: "17:15"
      stops:
        - {station: K01, departure: "17:15:00"}
        - {station: K02, arrival: "17:19:00", departure: "17:20:00"}
        - {station: K03, arrival: "17:23:30", departure: "17:24:30"}
        - {station: K04, arrival: "17:28:00", departure: "17:29:00"}
        - {station: K05, arrival: "17:32:30", departure: "17:33:30"}
        - {station: K06, arrival: "17:37:00"}
      repeat: {every_min: 30, until: "18:15", number_step: 2}
    # all stations K10 → K01, every 30 min: 35 trips R3000 … R3068
    - id: R3000
      rolling_stock: kiss
      route: [K10, K09, K08, K07, K06, K05, K04, K03, K02, K01]
      departure: "06:00"
      stops:
        - {station: K10, departure: "06:00:00"}
        - {station: K09, arrival: "06:04:00", departure: "06:05:00"}
        - {station: K08, arrival: "06:08:30", departure: "06:09:30"}
        - {station: K07, arrival: "06:13:30", departure: "06:14:30"}
        - {station: K06, arrival: "06:18:00", departure: "06:19:00"}
        - {station: K05, arrival: "06:22:30", departure: "06:23:30"}
        - {station: K04, arrival: "06:27:00", departure: "06:28:00"}
        - {station: K03, arrival: "06:31:30", departure: "06:32:30"}
        - {station: K02, arrival: "06:36:00", departure: "06:37:00"}
        - {station: K01, arrival: "06:41:00"}
      repeat: {every_min: 30, until: "23:00", number_step: 2}
    # peak extra K06 → K01 (short turn), morning: 4 trips R3100 … R3106
    - id: R3100
      rolling_stock: kiss
      route: [K06, K05, K04, K03, K02, K01]
      departure: "07:00"
      stops:
        - {station: K06, departure: "07:00:00"}
        - {station: K05, arrival: "07:03:30", departure: "07:04:30"}
        - {station: K04, arrival: "07:08:00", departure: "07:09:00"}
        - {station: K03, arrival: "07:12:30", departure: "07:13:30"}
        - {station: K02, arrival: "07:17:00", departure: "07:18:00"}
        - {station: K01, arrival: "07:22:00"}
      repeat: {every_min: 30, until: "08:30", number_step: 2}
    # peak extra K06 → K01 (short turn), evening: 4 trips R3200 … R3206
    - id: R3200
      rolling_stock: kiss
      route: [K06, K05, K04, K03, K02, K01]
      departure: "17:00"
      stops:
        - {station: K06, departure: "17:00:00"}
        - {station: K05, arrival: "17:03:30", departure: "17:04:30"}
        - {station: K04, arrival: "17:08:00", departure: "17:09:00"}
        - {station: K03, arrival: "17:12:30", departure: "17:13:30"}
        - {station: K02, arrival: "17:17:00", departure: "17:18:00"}
        - {station: K01, arrival: "17:22:00"}
      repeat: {every_min: 30, until: "18:30", number_step: 2}
  # Every trip is in a circulation: the 8 units reverse at K01, K06 or K10 (turnback
  # stations) after ≥ 10 min (estimate); a unit stabled for more than an hour starts a
  # new piece (KISSnn.2).
  circulations:
    - {id: KISS01.1, min_turnaround_s: 600,
       services: [R3001, R3004, R3009, R3012, R3017, R3020, R3025, R3028, R3033,
                 R3036, R3041, R3044, R3049, R3052, R3057, R3060, R3065, R3068]}
    - {id: KISS02.1, min_turnaround_s: 600,
       services: [R3000, R3005, R3008, R3013, R3016, R3021, R3024, R3029, R3032,
                 R3037, R3040, R3045, R3048, R3053, R3056, R3061, R3064, R3069]}
    - {id: KISS03.1, min_turnaround_s: 600,
       services: [R3003, R3006, R3011, R3014, R3019, R3022, R3027, R3030, R3035,
                 R3038, R3043, R3046, R3051, R3054, R3059, R3062, R3067]}
    - {id: KISS04.1, min_turnaround_s: 600,
       services: [R3002, R3007, R3010, R3015, R3018, R3023, R3026, R3031, R3034,
                 R3039, R3042, R3047, R3050, R3055, R3058, R3063, R3066]}
    - {id: KISS05.1, min_turnaround_s: 600,
       services: [R3100, R3103, R3106]}
    - {id: KISS05.2, min_turnaround_s: 600,
       services: [R3201, R3204]}
    - {id: KISS06.1, min_turnaround_s: 600,
       services: [R3101, R3104]}
    - {id: KISS07.1, min_turnaround_s: 600,
       services: [R3102, R3105]}
    - {id: KISS07.2, min_turnaround_s: 600,
       services: [R3200, R3203, R3206]}
    - {id: KISS08.1, min_turnaround_s: 600,
       services: [R3202, R3205]}
