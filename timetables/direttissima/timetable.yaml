# Direttissima: the timetable (part of ../direttissima.yaml).
#
# A realistic weekday pattern, 06:00–23:00 departures, both directions, all run by
# single ETR1000 units. INVENTED, not Trenitalia's timetable: the mix (about four
# Frecciarossa an hour each way at :00/:35/:45 plus an Arezzo or a stopping train) is
# of the order of the real Firenze–Roma service (Frecciarossa + Italo; Italo's AGVs
# are replaced by ETR1000s here).
#
# Numbering: trains towards Roma (up) odd, towards Firenze (down) even, in the style of
# Trenitalia's 9xxx Frecciarossa numbers; each repeat copy adds 2 (number_step: 2), so
# FR9501 at 06:00 is followed by FR9503 at 07:00, FR9505 at 08:00 …
#
# Running times: re-timed with the coupled engine (`python scripts/retime.py
# timetables/direttissima.yaml --write`): each leg is the running time of the slowest
# copy of its service in an undisturbed coupled run of the day (SUMO + the ETR1000's
# physics + this power supply), rounded up to the half minute, so that every arrival is
# 0–30 s early when nothing goes wrong; 2 min dwell at every intermediate stop (estimate).
# No recovery margin is left: a weaker supply (an outage) shows up as delay. Firenze
# SMN–Roma Termini takes 75 min with the Tiburtina stop and 73 min non-stop here (the
# real Frecciarossa is timetabled at ~1 h 31 min, with longer node margins).
#
# The stopping pattern (Arezzo, Chiusi, Orvieto, Orte) is hypothetical: in reality such
# trains leave the Direttissima at the interconnections for the old line. Slots are
# chosen so that no train catches up the one ahead of it: interpolating the timed
# points linearly, consecutive trains stay ≥ 3 min apart everywhere (3.3 min at worst
# towards Firenze, 5 min towards Roma).
timetable:
  services:
    # Frecciarossa, Roma Tiburtina only, hourly at :00: 17 trips, FR9501 … FR9533
    - id: FR9501
      rolling_stock: etr1000
      route: [FI_SMN, RM_TIB, RM_TER]
      departure: "06:00"
      stops:
        - {station: FI_SMN, departure: "06:00"}
        - {station: RM_TIB, arrival: "07:08", departure: "07:10"}
        - {station: RM_TER, arrival: "07:15"}
      repeat: {every_min: 60, until: "22:00", number_step: 2}
    # Frecciarossa, Roma Tiburtina only, hourly at :35: 17 trips, FR9601 … FR9633
    - id: FR9601
      rolling_stock: etr1000
      route: [FI_SMN, RM_TIB, RM_TER]
      departure: "06:35"
      stops:
        - {station: FI_SMN, departure: "06:35"}
        - {station: RM_TIB, arrival: "07:43:30", departure: "07:45:30"}
        - {station: RM_TER, arrival: "07:50:30"}
      repeat: {every_min: 60, until: "22:35", number_step: 2}
    # Frecciarossa non-stop, hourly at :45: 16 trips, FR9301 … FR9331
    - id: FR9301
      rolling_stock: etr1000
      route: [FI_SMN, RM_TER]
      departure: "06:45"
      stops:
        - {station: FI_SMN, departure: "06:45"}
        - {station: RM_TER, arrival: "07:58"}
      repeat: {every_min: 60, until: "21:45", number_step: 2}
    # Frecciarossa calling at Arezzo, every 2 h at :15 (odd hours): 8 trips, FR9701 … FR9715
    - id: FR9701
      rolling_stock: etr1000
      route: [FI_SMN, ARZ, RM_TIB, RM_TER]
      departure: "07:15"
      stops:
        - {station: FI_SMN, departure: "07:15"}
        - {station: ARZ, arrival: "07:36:30", departure: "07:38:30"}
        - {station: RM_TIB, arrival: "08:28", departure: "08:30"}
        - {station: RM_TER, arrival: "08:35"}
      repeat: {every_min: 120, until: "21:15", number_step: 2}
    # stopping pattern (Arezzo, Chiusi, Orvieto, Orte), every 2 h at :05 (even hours): 9 trips, FR9801 … FR9817
    - id: FR9801
      rolling_stock: etr1000
      route: [FI_SMN, ARZ, CHI, ORV, ORT, RM_TIB, RM_TER]
      departure: "06:05"
      stops:
        - {station: FI_SMN, departure: "06:05"}
        - {station: ARZ, arrival: "06:26:30", departure: "06:28:30"}
        - {station: CHI, arrival: "06:43:30", departure: "06:45:30"}
        - {station: ORV, arrival: "06:57:30", departure: "06:59:30"}
        - {station: ORT, arrival: "07:11:30", departure: "07:13:30"}
        - {station: RM_TIB, arrival: "07:32:30", departure: "07:34:30"}
        - {station: RM_TER, arrival: "07:39:30"}
      repeat: {every_min: 120, until: "22:05", number_step: 2}
    # Frecciarossa, Roma Tiburtina only, hourly at :10: 17 trips, FR9500 … FR9532
    - id: FR9500
      rolling_stock: etr1000
      route: [RM_TER, RM_TIB, FI_SMN]
      departure: "06:10"
      stops:
        - {station: RM_TER, departure: "06:10"}
        - {station: RM_TIB, arrival: "06:15", departure: "06:17"}
        - {station: FI_SMN, arrival: "07:25"}
      repeat: {every_min: 60, until: "22:10", number_step: 2}
    # Frecciarossa, Roma Tiburtina only, hourly at :45: 17 trips, FR9600 … FR9632
    - id: FR9600
      rolling_stock: etr1000
      route: [RM_TER, RM_TIB, FI_SMN]
      departure: "06:45"
      stops:
        - {station: RM_TER, departure: "06:45"}
        - {station: RM_TIB, arrival: "06:50", departure: "06:52"}
        - {station: FI_SMN, arrival: "08:00"}
      repeat: {every_min: 60, until: "22:45", number_step: 2}
    # Frecciarossa non-stop, hourly at :55: 16 trips, FR9300 … FR9330
    - id: FR9300
      rolling_stock: etr1000
      route: [RM_TER, FI_SMN]
      departure: "06:55"
      stops:
        - {station: RM_TER, departure: "06:55"}
        - {station: FI_SMN, arrival: "08:07:30"}
      repeat: {every_min: 60, until: "21:55", number_step: 2}
    # Frecciarossa calling at Arezzo, every 2 h at :25 (odd hours): 8 trips, FR9700 … FR9714
    - id: FR9700
      rolling_stock: etr1000
      route: [RM_TER, RM_TIB, ARZ, FI_SMN]
      departure: "07:25"
      stops:
        - {station: RM_TER, departure: "07:25"}
        - {station: RM_TIB, arrival: "07:30", departure: "07:32"}
        - {station: ARZ, arrival: "08:21:30", departure: "08:23:30"}
        - {station: FI_SMN, arrival: "08:45"}
      repeat: {every_min: 120, until: "21:25", number_step: 2}
    # stopping pattern (Orte, Orvieto, Chiusi, Arezzo), every 2 h at :15 (even hours): 9 trips, FR9800 … FR9816
    - id: FR9800
      rolling_stock: etr1000
      route: [RM_TER, RM_TIB, ORT, ORV, CHI, ARZ, FI_SMN]
      departure: "06:15"
      stops:
        - {station: RM_TER, departure: "06:15"}
        - {station: RM_TIB, arrival: "06:20", departure: "06:22"}
        - {station: ORT, arrival: "06:41", departure: "06:43"}
        - {station: ORV, arrival: "06:55", departure: "06:57"}
        - {station: CHI, arrival: "07:09", departure: "07:11"}
        - {station: ARZ, arrival: "07:26", departure: "07:28"}
        - {station: FI_SMN, arrival: "07:49:30"}
      repeat: {every_min: 120, until: "22:15", number_step: 2}
  # Four units' whole days: each reverses at a terminus (Firenze SMN and Roma Termini
  # are turnback stations) after at least 20 min (estimate: cleaning, crew change),
  # taking the first free departure. The other trips are run by units not modelled
  # as circulations (each trip then starts and ends on its own).
  circulations:
    - id: ETR1000-U01
      min_turnaround_s: 1200   # estimate
      services: [FR9501, FR9602, FR9607, FR9704, FR9707, FR9518, FR9523, FR9624]
    - id: ETR1000-U02
      min_turnaround_s: 1200   # estimate
      services: [FR9500, FR9505, FR9606, FR9611, FR9706, FR9709, FR9522, FR9527]
    - id: ETR1000-U03
      min_turnaround_s: 1200   # estimate
      services: [FR9801, FR9504, FR9509, FR9610, FR9615, FR9708, FR9711, FR9526]
    - id: ETR1000-U04
      min_turnaround_s: 1200   # estimate
      services: [FR9800, FR9605, FR9608, FR9613, FR9616, FR9621, FR9324, FR9629]
