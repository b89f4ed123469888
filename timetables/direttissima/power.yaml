# Direttissima: power supply (part of ../direttissima.yaml).
#
# 3 kV DC: 16 diode-rectifier substations (SSE) 15.5–17.5 km apart, each feeding both
# tracks, with a paralleling post (posto di parallelo) midway between each pair tying
# the two tracks' catenaries together. Positions are ESTIMATES on the brief's
# "every ~15–20 km" (the real SSE list of the DD is not in our sources); the place in
# each name is only the nearest town to the modelled position. Electrical values:
# dc-traction-power.md (Italian 3 kV practice) and seed 000.
power_supply:
  max_voltage_v: 3900   # EN 50163 Umax2 for 3 kV (notes); also seed 000's regeneration limit
  min_voltage_v: 2000   # EN 50163 Umin1 for 3 kV (notes)
  conductors:
    # 540 mm² catenary (contact wires + messenger + feeders in parallel): 0.034 Ω/km;
    # S60 rail pair 0.011 Ω/km per track (notes, PKP data; the DD's heavy HS catenary
    # is taken as the 540 mm² case — estimate).
    - {track: "1", catenary_resistance_ohm_per_km: 0.034, rail_resistance_ohm_per_km: 0.011}
    - {track: "2", catenary_resistance_ohm_per_km: 0.034, rail_resistance_ohm_per_km: 0.011}
  # Every substation: 3600 V no-load (notes: Italian 3 kV SSE output 3.6 kV), 0.08 Ω
  # Thevenin resistance (notes: 0.05–0.15 Ω for 2 × 5.4 MW; 0.08 Ω chosen — estimate),
  # diode rectifiers (no return to the grid: Italian practice), 2 × 5.4 MW groups
  # (notes: typical design) = 10.8 MW rating.
  substations:
    - {id: SSE01, name: model SSE near Firenze S.M.N., chainage_m: 500, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE02, name: model SSE near San Donato, chainage_m: 16000, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE03, name: model SSE near Valdarno Nord, chainage_m: 33500, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE04, name: model SSE near Valdarno Sud, chainage_m: 50000, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE05, name: model SSE near Arezzo, chainage_m: 67500, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE06, name: model SSE near Val di Chiana Nord, chainage_m: 85000, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE07, name: model SSE near Val di Chiana, chainage_m: 101500, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE08, name: model SSE near Chiusi, chainage_m: 119000, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE09, name: model SSE near Fabro, chainage_m: 136000, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE10, name: model SSE near Orvieto, chainage_m: 152000, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE11, name: model SSE near Baschi, chainage_m: 169500, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE12, name: model SSE near Orte, chainage_m: 187000, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE13, name: model SSE near Gallese, chainage_m: 203500, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE14, name: model SSE near Civita Castellana, chainage_m: 221000, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE15, name: model SSE near Settebagni, chainage_m: 238500, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
    - {id: SSE16, name: model SSE near Roma Termini, chainage_m: 255500, tracks: ["1", "2"],
       no_load_voltage_v: 3600, internal_resistance_ohm: 0.08, type: diode, power_rating_w: 10.8e6}
  # Paralleling posts midway between neighbouring substations (positions follow from
  # the substations; solid ties, resistance 0 — estimate).
  paralleling_posts:
    - {id: PP01, chainage_m: 8250, tracks: ["1", "2"]}   # between SSE01 and SSE02
    - {id: PP02, chainage_m: 24750, tracks: ["1", "2"]}   # between SSE02 and SSE03
    - {id: PP03, chainage_m: 41750, tracks: ["1", "2"]}   # between SSE03 and SSE04
    - {id: PP04, chainage_m: 58750, tracks: ["1", "2"]}   # between SSE04 and SSE05
    - {id: PP05, chainage_m: 76250, tracks: ["1", "2"]}   # between SSE05 and SSE06
    - {id: PP06, chainage_m: 93250, tracks: ["1", "2"]}   # between SSE06 and SSE07
    - {id: PP07, chainage_m: 110250, tracks: ["1", "2"]}   # between SSE07 and SSE08
    - {id: PP08, chainage_m: 127500, tracks: ["1", "2"]}   # between SSE08 and SSE09
    - {id: PP09, chainage_m: 144000, tracks: ["1", "2"]}   # between SSE09 and SSE10
    - {id: PP10, chainage_m: 160750, tracks: ["1", "2"]}   # between SSE10 and SSE11
    - {id: PP11, chainage_m: 178250, tracks: ["1", "2"]}   # between SSE11 and SSE12
    - {id: PP12, chainage_m: 195250, tracks: ["1", "2"]}   # between SSE12 and SSE13
    - {id: PP13, chainage_m: 212250, tracks: ["1", "2"]}   # between SSE13 and SSE14
    - {id: PP14, chainage_m: 229750, tracks: ["1", "2"]}   # between SSE14 and SSE15
    - {id: PP15, chainage_m: 247000, tracks: ["1", "2"]}   # between SSE15 and SSE16
