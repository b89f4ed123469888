# Metro 750 V: a dense urban third-rail metro line, 20 km, 20 stations, 2.5 min peak
# headway, 4-car EMUs with strong regenerative braking and two stationary storage units.
#
# FICTIONAL line (names invented), built to the proportions of a modern European metro:
# the case where exchanging braking energy between trains — and into wayside storage —
# matters most, because trains brake every ~70 s and the diode substations cannot send
# energy back to the grid. Sources: dc-traction-power.md (EN 50163 voltages, the 750 V
# example's rail resistance) and the brief's ranges; every other number is an estimate
# and says so. Timetable and circulations: metro-750v/timetable.yaml.
name: metro-750v
description: >-
  Fictional 20.6 km double-track 750 V DC third-rail metro, 20 stations ~1.05 km apart,
  9 diode substations every 2.5 km, one supercapacitor and one battery; 522 trips
  05:30–23:30, 2.5 min headway in the peaks, 30 units.
include:
  - metro-750v/timetable.yaml
simulation:
  start: "05:20"
  end: "24:10"          # last trips (23:30) arrive at 00:02:40
  step_s: 0.5           # estimate: short step for 70 s station-to-station runs

line:
  id: metro-750v
  name: Linea M (fictional) Nord – Sud
  length_m: 20650         # estimate: 20.25 km between the terminal stops + 400 m of tail tracks at S20
  electrification: {system: dc, nominal_voltage_v: 750}   # brief: 750 V DC (EN 50163 U_n)
  tracks:
    - {id: "1", direction: up, name: towards Sud}
    - {id: "2", direction: down, name: towards Nord}
  # Stations 950–1200 m apart (estimate, typical urban metro spacing); trains stop with
  # their head at the station chainage on both tracks (no platforms listed: the default).
  stations:
    - {id: S01, name: Nord (terminus), chainage_m: 300, turnback: true}
    - {id: S02, name: Ospedale, chainage_m: 1350}
    - {id: S03, name: Università, chainage_m: 2350}
    - {id: S04, name: Parco Fluviale, chainage_m: 3500}
    - {id: S05, name: Mercato (interchange), chainage_m: 4450}
    - {id: S06, name: Via Roma, chainage_m: 5500}
    - {id: S07, name: Arsenale, chainage_m: 6600}
    - {id: S08, name: Porta Est, chainage_m: 7600}
    - {id: S09, name: Teatro, chainage_m: 8800}
    - {id: S10, name: Centrale (interchange), chainage_m: 9850}
    - {id: S11, name: Duomo, chainage_m: 10850}
    - {id: S12, name: Ponte Vecchio, chainage_m: 11800}
    - {id: S13, name: Castello, chainage_m: 12900}
    - {id: S14, name: Fiera, chainage_m: 13950}
    - {id: S15, name: Stazione FS (interchange), chainage_m: 14950}
    - {id: S16, name: Giardini, chainage_m: 16100}
    - {id: S17, name: Quartiere Sud, chainage_m: 17100}
    - {id: S18, name: Lido, chainage_m: 18150}
    - {id: S19, name: Aeroporto Parcheggi, chainage_m: 19250}
    - {id: S20, name: Sud (terminus), chainage_m: 20250, turnback: true}
  gradients:            # estimates: river crossing in tunnel (dip) and a hill between S12 and S14
    - {from_m: 2500, to_m: 3500, gradient_permille: -30}
    - {from_m: 3500, to_m: 4300, gradient_permille: 30}
    - {from_m: 12100, to_m: 12900, gradient_permille: 25}
    - {from_m: 12900, to_m: 13800, gradient_permille: -25}
  curves:               # estimates
    - {from_m: 8800, to_m: 9900, radius_m: 300}
    - {from_m: 15900, to_m: 16400, radius_m: 500}
  speed_limits:
    - {from_m: 0, to_m: 700, speed_kmh: 40}          # estimate: S01 terminal zone and crossovers
    - {from_m: 700, to_m: 19850, speed_kmh: 80}      # brief: 80–90 km/h metro; 80 chosen
    - {from_m: 19850, to_m: 20650, speed_kmh: 40}      # estimate: S20 terminal zone
    - {from_m: 8800, to_m: 9900, speed_kmh: 60}      # estimate: 300 m curve
  signals:
    block_length_m: 400  # estimate: fixed-block equivalent of the line's train protection
                         # (CBTC moving block cannot be expressed, see docs/scenario.md)
  crossovers:            # estimates: scissors crossovers on the approach to S01 and beyond S20, one at S10 for short turns
    - {id: X01_12, chainage_m: 500, from_track: "1", to_track: "2", speed_kmh: 40}
    - {id: X01_21, chainage_m: 550, from_track: "2", to_track: "1", speed_kmh: 40}
    - {id: X10_12, chainage_m: 9600, from_track: "1", to_track: "2", speed_kmh: 40}
    - {id: X10_21, chainage_m: 9650, from_track: "2", to_track: "1", speed_kmh: 40}
    - {id: X20_12, chainage_m: 20450, from_track: "1", to_track: "2", speed_kmh: 40}
    - {id: X20_21, chainage_m: 20500, from_track: "2", to_track: "1", speed_kmh: 40}

rolling_stock:
  metro4:
    name: 4-car metro EMU, 3 of 4 cars motored (generic)
    source: >-
      generic modern metro EMU built to the brief's envelope (160–200 t loaded, 80–90 km/h,
      strong regeneration down to a few km/h); all values are estimates
    tare_mass_t: 140           # estimate: 4 × 35 t
    load_mass_t: 40            # estimate: ~570 passengers × 70 kg (4 per m² standing)
    length_m: 86               # estimate: 4 × 21.5 m
    rotating_mass_factor: 1.08 # estimate inside the notes' 1.04–1.10 for multiple units
    max_speed_kmh: 90          # estimate (brief: 80–90); line limited to 80
    davis:                     # estimate: 5.9 kN at 80 km/h (tunnel running)
      a_n: 2500
      b_n_per_m_per_s: 40
      c_n_per_m_per_s2: 5.0
    traction:
      # 240 kN up to 33 km/h, then 2.2 MW at the wheel: 240/(180 × 1.08) = 1.23 m/s² start (estimate)
      effort:
        speed_kmh: [0, 33, 50, 60, 70, 80, 90]
        force_kn: [240, 240, 158.4, 132.0, 113.1, 99.0, 88.0]
      max_power_w: 2.2e6       # estimate
      motored_weight_share: 0.75   # estimate: 3 of 4 cars motored
    braking:
      electric:
        # strong regeneration: 250 kN (1.29 m/s²) from 40 km/h down to 4 km/h, then fading
        # to 0 at standstill (estimate; brief: electric brake down to a few km/h)
        effort:
          speed_kmh: [0, 4, 40, 60, 80, 90]
          force_kn: [0, 250, 250, 166.7, 125.0, 111.1]
        max_power_w: 2.78e6    # estimate: 250 kN × 40 km/h
      pneumatic:
        service_deceleration_m_per_s2: 1.0   # estimate
        emergency_deceleration_m_per_s2: 1.3 # estimate (metro emergency brake 1.2–1.5 m/s²)
      blending: electric_first
      service_deceleration_m_per_s2: 0.9     # estimate: metro service braking
    adhesion: {model: curtius_kniffler, scale: 1.0}   # estimate: dry rail in tunnel
    effort_time_constant_s: 0.7  # estimate: fast IGBT drive with jerk limit
    efficiency: {mechanical: 0.97, electrical: 0.91}  # estimates
    auxiliary_power_w: 80000     # estimate: HVAC + lighting, 4 cars
    max_regen_voltage_v: 950     # estimate: below EN 50163 Umax2 = 1000 V for 750 V (notes)
    traction_current_limitation:
      # estimate: EN 50388 principle; full power down to 675 V (0.9 U_n), none at 500 V (Umin1)
      voltage_v: [500, 600, 675]
      power_fraction: [0.0, 0.5, 1.0]

power_supply:
  max_voltage_v: 1000   # EN 50163 Umax2 for 750 V (notes)
  min_voltage_v: 500    # EN 50163 Umin1 for 750 V (notes)
  conductors:
    # Third rail, not overhead: 0.02 Ω/km (estimate in the brief's 0.015–0.03 Ω/km for
    # steel/aluminium conductor rail; the notes' 750 V example uses a 0.131 Ω/km overhead
    # contact line, which would not carry 3 kA trains at this density). Running rails
    # 0.018 Ω/km (notes' 750 V example).
    - {track: "1", catenary_resistance_ohm_per_km: 0.02, rail_resistance_ohm_per_km: 0.018}
    - {track: "2", catenary_resistance_ohm_per_km: 0.02, rail_resistance_ohm_per_km: 0.018}
  # 9 substations ~2.5 km apart (brief: every 2–3 km), each feeding both tracks (the two
  # tracks are tied at every substation busbar; no separate paralleling posts).
  # 825 V no-load (estimate in the brief's 790–825 V), 0.03 Ω (estimate; notes' 750 V
  # example: 33 mΩ), diode rectifiers (no return to the grid), 3 MW (estimate).
  substations:
    - {id: SS01, chainage_m: 200, tracks: ["1", "2"], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, type: diode, power_rating_w: 3.0e6}
    - {id: SS02, chainage_m: 2700, tracks: ["1", "2"], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, type: diode, power_rating_w: 3.0e6}
    - {id: SS03, chainage_m: 5200, tracks: ["1", "2"], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, type: diode, power_rating_w: 3.0e6}
    - {id: SS04, chainage_m: 7700, tracks: ["1", "2"], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, type: diode, power_rating_w: 3.0e6}
    - {id: SS05, chainage_m: 10200, tracks: ["1", "2"], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, type: diode, power_rating_w: 3.0e6}
    - {id: SS06, chainage_m: 12700, tracks: ["1", "2"], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, type: diode, power_rating_w: 3.0e6}
    - {id: SS07, chainage_m: 15200, tracks: ["1", "2"], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, type: diode, power_rating_w: 3.0e6}
    - {id: SS08, chainage_m: 17700, tracks: ["1", "2"], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, type: diode, power_rating_w: 3.0e6}
    - {id: SS09, chainage_m: 20250, tracks: ["1", "2"], no_load_voltage_v: 825,
       internal_resistance_ohm: 0.03, type: diode, power_rating_w: 3.0e6}
  storage:
    # Supercapacitor with its own DC/DC converter, midway between SS05 and SS06 where
    # the line is weakest (estimate; cf. Siemens Sitras SES-class units, ~1 MW).
    - id: SC01
      chainage_m: 11450
      tracks: ["1", "2"]
      technology: supercapacitor
      capacity_kwh: 6.0          # estimate: ~half the kinetic energy of one loaded train at 80 km/h (13 kWh)
      rated_voltage_v: 900       # estimate: bank voltage at full charge (E = 900·√SOC)
      series_resistance_ohm: 0.02   # estimate
      max_power_w: 1.5e6         # estimate
      max_current_a: 2000        # estimate
      efficiency: 0.95           # estimate
      soc_initial: 0.5
      soc_min: 0.25              # estimate: half the rated voltage
      soc_max: 1.0
      control:
        mode: converter
        charge_above_v: 850      # estimate: above the 825 V no-load, i.e. only surplus regeneration
        discharge_below_v: 760   # estimate: supports the line when trains pull it below ~0.95 × no-load
    # Battery connected directly to the busbar (passive, seed 000's model), midway
    # between SS03 and SS04: it floats near the no-load voltage, takes up surplus
    # regeneration and supports the line without a converter (estimate).
    - id: BAT01
      chainage_m: 6450
      tracks: ["1", "2"]
      technology: battery
      capacity_kwh: 200          # estimate
      open_circuit_voltage:      # estimate: Li-ion string sized so mid-SOC is just under 825 V
        soc: [0.0, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0]
        voltage_v: [700, 760, 795, 810, 822, 840, 870]
      series_resistance_ohm: 0.03   # estimate
      parallel_resistance_ohm: 500  # estimate: self-discharge
      max_power_w: 1.0e6         # estimate
      max_current_a: 1500        # estimate
      efficiency: 0.92           # estimate
      soc_initial: 0.6
      soc_min: 0.1
      soc_max: 0.9
      control: {mode: passive}
