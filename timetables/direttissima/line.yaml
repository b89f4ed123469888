# Direttissima Firenze–Roma: the line (part of ../direttissima.yaml).
#
# Chainage: model chainage in metres from the buffer stops of Firenze Santa Maria
# Novella (0) to beyond the Roma Termini stop (256.5 km); "up" = towards Roma.
# This is NOT RFI's official kilometrage (which runs in several series with breaks):
# positions are estimates from map distances between the places named, scaled so the
# whole route is ~256 km, in the 250–260 km range published for Firenze SMN–Roma
# Termini via the Direttissima.
#
# Sources: the brief / train-dynamics.md / dc-traction-power.md where noted;
# everything marked "estimate" is an engineering guess, not a published value.
line:
  id: direttissima
  name: Firenze S.M.N. – Roma Termini (Direttissima, DD)
  length_m: 256500            # estimate: 250–260 km Firenze SMN–Roma Termini (brief)
  electrification:
    system: dc
    nominal_voltage_v: 3000   # published: the DD is electrified at 3 kV DC (seed 000)
  tracks:
    # Double track (published). Which physical track is which does not matter here:
    # track 1 carries the trains towards Roma (up), track 2 those towards Firenze (down).
    - {id: "1", direction: up, name: towards Roma}
    - {id: "2", direction: down, name: towards Firenze}
  stations:
    # Served by the Frecciarossa: Firenze SMN, (Campo di Marte), Arezzo (few trains),
    # Roma Tiburtina, Roma Termini. Chiusi, Orvieto, Orte and Settebagni are stations
    # of the old line next to the DD interconnections: HS trains do not stop there in
    # reality; here they stand on the line so that stopping patterns can use them.
    - id: FI_SMN
      name: Firenze Santa Maria Novella
      chainage_m: 300         # estimate: stop 300 m from the buffer stops (terminus)
      turnback: true          # terminus: trains reverse here (published: SMN is a terminus)
    - id: FI_CDM
      name: Firenze Campo di Marte
      chainage_m: 3500        # estimate: ~3.5 km from SMN on the Firenze node
    - id: FI_ROV
      name: Firenze Rovezzano (start of the Direttissima)
      chainage_m: 6500        # estimate
    - id: ARZ
      name: Arezzo
      chainage_m: 64000       # estimate; the real station is on the old line, reached by
                              # the Arezzo Nord/Sud interconnections
    - id: CHI
      name: Chiusi-Chianciano Terme
      chainage_m: 115000      # estimate (old-line station at the Chiusi interconnection)
    - id: ORV
      name: Orvieto
      chainage_m: 152500      # estimate (old-line station between Orvieto Nord/Sud)
    - id: ORT
      name: Orte
      chainage_m: 191000      # estimate (old-line station between Orte Nord/Sud)
    - id: STB
      name: Settebagni (end of the Direttissima)
      chainage_m: 241500      # estimate
    - id: RM_TIB
      name: Roma Tiburtina
      chainage_m: 252000      # estimate: ~4 km before Termini
    - id: RM_TER
      name: Roma Termini
      chainage_m: 256200      # estimate: stop 300 m before the buffer stops (terminus)
      turnback: true          # terminus: trains reverse here
  # Gradient profile: ALL ESTIMATES. Built so that the elevations at the named places
  # match their approximate heights above sea level (Firenze ~50 m, Valdarno ~125–145 m,
  # Arezzo ~250 m, Val di Chiana ~250 m, Paglia valley at Orvieto ~110 m, Tiber at Orte
  # ~55 m, Roma ~25–50 m) and never exceed the DD's ~8 ‰ ruling gradient (brief).
  # Positive = uphill towards Roma.
  gradients:
    - {from_m: 0, to_m: 3500, gradient_permille: 1.4}          # estimate, Firenze node
    - {from_m: 3500, to_m: 6500, gradient_permille: 1.7}       # estimate
    - {from_m: 6500, to_m: 24000, gradient_permille: 3.7}      # estimate: San Donato tunnel, climb to the Valdarno
    - {from_m: 24000, to_m: 43000, gradient_permille: 1.0}     # estimate: along the Arno, Valdarno Nord–Sud
    - {from_m: 43000, to_m: 64000, gradient_permille: 5.0}     # estimate: climb to Arezzo (~250 m)
    - {from_m: 64000, to_m: 115000, gradient_permille: 0.1}    # estimate: Val di Chiana, nearly level
    - {from_m: 115000, to_m: 130000, gradient_permille: -1.0}  # estimate
    - {from_m: 130000, to_m: 145000, gradient_permille: -7.5}  # estimate: descent to the Paglia (steepest on the model)
    - {from_m: 145000, to_m: 152500, gradient_permille: -2.3}  # estimate: Paglia viaduct to Orvieto
    - {from_m: 152500, to_m: 191000, gradient_permille: -1.4}  # estimate: Tiber valley to Orte
    - {from_m: 191000, to_m: 205000, gradient_permille: 3.0}   # estimate: hills south of Orte
    - {from_m: 205000, to_m: 230000, gradient_permille: -2.5}  # estimate
    - {from_m: 230000, to_m: 241500, gradient_permille: -0.8}  # estimate: to Settebagni
    - {from_m: 241500, to_m: 252000, gradient_permille: 0.9}   # estimate: Roma node
    - {from_m: 252000, to_m: 256500, gradient_permille: 3.3}   # estimate: Tiburtina–Termini
  # Structures (comments only: the format has no tunnel field, see docs/scenario.md):
  # San Donato tunnel (~11 km) after Rovezzano, modelled at ~11–22 km; Paglia viaduct
  # (~5.4 km) north of Orvieto, modelled at ~145–150 km. Lengths as commonly cited,
  # positions estimates.
  # Curves: estimates. The 250 km/h sections have large radii (≥ 3000 m); the nodes are tight.
  curves:
    - {from_m: 500, to_m: 1500, radius_m: 400}       # estimate: SMN throat
    - {from_m: 3000, to_m: 4200, radius_m: 600}      # estimate: Campo di Marte
    - {from_m: 6500, to_m: 8000, radius_m: 1500}     # estimate: Rovezzano junction
    - {from_m: 62000, to_m: 66000, radius_m: 4000}   # estimate: past Arezzo
    - {from_m: 188000, to_m: 193000, radius_m: 3500} # estimate: Orte
    - {from_m: 241000, to_m: 243500, radius_m: 1200} # estimate: Settebagni junction
    - {from_m: 251000, to_m: 253000, radius_m: 800}  # estimate: Tiburtina
  speed_limits:
    - {from_m: 0, to_m: 3500, speed_kmh: 60}         # estimate: Firenze node (SMN–Campo di Marte)
    - {from_m: 3500, to_m: 6500, speed_kmh: 100}     # estimate: Campo di Marte–Rovezzano
    - {from_m: 6500, to_m: 12000, speed_kmh: 200}    # estimate: Rovezzano junction to the San Donato tunnel
    - {from_m: 12000, to_m: 241500, speed_kmh: 250}  # published: 250 km/h line speed on most of the DD (brief)
    - {from_m: 241500, to_m: 252000, speed_kmh: 150} # estimate: Settebagni–Roma Tiburtina
    - {from_m: 252000, to_m: 256500, speed_kmh: 60}  # estimate: Roma node
  signals:
    block_length_m: 1350      # estimate at the low end of the brief's 1.35–2 km block sections
  # Crossovers at the interconnections (both ways: 1→2 and 2→1, so a train can be
  # switched to the other track in either direction) and in the terminal throats.
  crossovers:
    - {id: X_SMN_12, chainage_m: 900, from_track: "1", to_track: "2", speed_kmh: 30}     # estimate: SMN throat
    - {id: X_SMN_21, chainage_m: 1100, from_track: "2", to_track: "1", speed_kmh: 30}    # estimate
    - {id: X_ROV_12, chainage_m: 7000, from_track: "1", to_track: "2", speed_kmh: 60}    # estimate: Rovezzano
    - {id: X_ROV_21, chainage_m: 7200, from_track: "2", to_track: "1", speed_kmh: 60}
    - {id: X_VAN_12, chainage_m: 24000, from_track: "1", to_track: "2", speed_kmh: 160}  # Valdarno Nord interconnection (position estimate; 160 km/h turnouts estimate)
    - {id: X_VAN_21, chainage_m: 24300, from_track: "2", to_track: "1", speed_kmh: 160}
    - {id: X_VAS_12, chainage_m: 43000, from_track: "1", to_track: "2", speed_kmh: 160}  # Valdarno Sud interconnection
    - {id: X_VAS_21, chainage_m: 43300, from_track: "2", to_track: "1", speed_kmh: 160}
    - {id: X_ARN_12, chainage_m: 60000, from_track: "1", to_track: "2", speed_kmh: 160}  # Arezzo Nord interconnection
    - {id: X_ARN_21, chainage_m: 60300, from_track: "2", to_track: "1", speed_kmh: 160}
    - {id: X_ARS_12, chainage_m: 70000, from_track: "1", to_track: "2", speed_kmh: 160}  # Arezzo Sud interconnection
    - {id: X_ARS_21, chainage_m: 70300, from_track: "2", to_track: "1", speed_kmh: 160}
    - {id: X_CHI_12, chainage_m: 114000, from_track: "1", to_track: "2", speed_kmh: 160} # Chiusi interconnection
    - {id: X_CHI_21, chainage_m: 114300, from_track: "2", to_track: "1", speed_kmh: 160}
    - {id: X_ORN_12, chainage_m: 148000, from_track: "1", to_track: "2", speed_kmh: 160} # Orvieto Nord
    - {id: X_ORN_21, chainage_m: 148300, from_track: "2", to_track: "1", speed_kmh: 160}
    - {id: X_ORS_12, chainage_m: 157000, from_track: "1", to_track: "2", speed_kmh: 160} # Orvieto Sud
    - {id: X_ORS_21, chainage_m: 157300, from_track: "2", to_track: "1", speed_kmh: 160}
    - {id: X_OTN_12, chainage_m: 187000, from_track: "1", to_track: "2", speed_kmh: 160} # Orte Nord
    - {id: X_OTN_21, chainage_m: 187300, from_track: "2", to_track: "1", speed_kmh: 160}
    - {id: X_OTS_12, chainage_m: 195000, from_track: "1", to_track: "2", speed_kmh: 160} # Orte Sud
    - {id: X_OTS_21, chainage_m: 195300, from_track: "2", to_track: "1", speed_kmh: 160}
    - {id: X_STB_12, chainage_m: 241000, from_track: "1", to_track: "2", speed_kmh: 60}  # Settebagni
    - {id: X_STB_21, chainage_m: 241200, from_track: "2", to_track: "1", speed_kmh: 60}
    - {id: X_TER_12, chainage_m: 255400, from_track: "1", to_track: "2", speed_kmh: 30} # estimate: Termini throat
    - {id: X_TER_21, chainage_m: 255600, from_track: "2", to_track: "1", speed_kmh: 30}
