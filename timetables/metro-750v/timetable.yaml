# Metro 750 V: the timetable (part of ../metro-750v.yaml).
#
# Every trip calls at all 20 stations: 25 s dwell, 30 s at the interchanges S05, S10,
# S15 (estimates; brief: 20–30 s). Running times: the minimum run of each leg for the
# metro4 EMU on this line (effort/power/Davis data, speed limits, gradients, 0.9 m/s²
# planned braking) plus 5 % (estimate), rounded up to 5 s: 22.96 min of running and
# 32 min 40 s end to end.
#
# Day: 05:30–06:52:30 every 7.5 min, 07:00–09:30 every 2.5 min (morning peak),
# 09:35–16:25 every 5 min, 16:30–19:30 every 2.5 min (evening peak), 19:37:30–23:30
# every 7.5 min; the same from both termini. Trip ids: U (towards Sud) or D (towards
# Nord), two digits for the period, two for the copy (U0201 = first morning-peak trip).
timetable:
  services:
    # S01 → S20, early morning, every 7.5 min: 12 trips U0101 … U0112
    - id: U0101
      rolling_stock: metro4
      route: [S01, S02, S03, S04, S05, S06, S07, S08, S09, S10, S11, S12, S13, S14, S15, S16, S17, S18, S19, S20]
      departure: "05:30:00"
      stops:
        - {station: S01, departure: "05:30:00"}
        - {station: S02, arrival: "05:31:35", departure: "05:32:00"}
        - {station: S03, arrival: "05:33:15", departure: "05:33:40"}
        - {station: S04, arrival: "05:35:00", departure: "05:35:25"}
        - {station: S05, arrival: "05:36:40", departure: "05:37:10"}
        - {station: S06, arrival: "05:38:25", departure: "05:38:50"}
        - {station: S07, arrival: "05:40:10", departure: "05:40:35"}
        - {station: S08, arrival: "05:41:50", departure: "05:42:15"}
        - {station: S09, arrival: "05:43:40", departure: "05:44:05"}
        - {station: S10, arrival: "05:45:30", departure: "05:46:00"}
        - {station: S11, arrival: "05:47:15", departure: "05:47:40"}
        - {station: S12, arrival: "05:48:50", departure: "05:49:15"}
        - {station: S13, arrival: "05:50:35", departure: "05:51:00"}
        - {station: S14, arrival: "05:52:15", departure: "05:52:40"}
        - {station: S15, arrival: "05:53:55", departure: "05:54:25"}
        - {station: S16, arrival: "05:55:45", departure: "05:56:10"}
        - {station: S17, arrival: "05:57:25", departure: "05:57:50"}
        - {station: S18, arrival: "05:59:05", departure: "05:59:30"}
        - {station: S19, arrival: "06:00:50", departure: "06:01:15"}
        - {station: S20, arrival: "06:02:40"}
      repeat: {every_min: 7.5, until: "06:52:30"}
    # S01 → S20, morning peak, every 2.5 min: 61 trips U0201 … U0261
    - id: U0201
      rolling_stock: metro4
      route: [S01, S02, S03, S04, S05, S06, S07, S08, S09, S10, S11, S12, S13, S14, S15, S16, S17, S18, S19, S20]
      departure: "07:00:00"
      stops:
        - {station: S01, departure: "07:00:00"}
        - {station: S02, arrival: "07:01:35", departure: "07:02:00"}
        - {station: S03, arrival: "07:03:15", departure: "07:03:40"}
        - {station: S04, arrival: "07:05:00", departure: "07:05:25"}
        - {station: S05, arrival: "07:06:40", departure: "07:07:10"}
        - {station: S06, arrival: "07:08:25", departure: "07:08:50"}
        - {station: S07, arrival: "07:10:10", departure: "07:10:35"}
        - {station: S08, arrival: "07:11:50", departure: "07:12:15"}
        - {station: S09, arrival: "07:13:40", departure: "07:14:05"}
        - {station: S10, arrival: "07:15:30", departure: "07:16:00"}
        - {station: S11, arrival: "07:17:15", departure: "07:17:40"}
        - {station: S12, arrival: "07:18:50", departure: "07:19:15"}
        - {station: S13, arrival: "07:20:35", departure: "07:21:00"}
        - {station: S14, arrival: "07:22:15", departure: "07:22:40"}
        - {station: S15, arrival: "07:23:55", departure: "07:24:25"}
        - {station: S16, arrival: "07:25:45", departure: "07:26:10"}
        - {station: S17, arrival: "07:27:25", departure: "07:27:50"}
        - {station: S18, arrival: "07:29:05", departure: "07:29:30"}
        - {station: S19, arrival: "07:30:50", departure: "07:31:15"}
        - {station: S20, arrival: "07:32:40"}
      repeat: {every_min: 2.5, until: "09:30:00"}
    # S01 → S20, off-peak day, every 5 min: 83 trips U0301 … U0383
    - id: U0301
      rolling_stock: metro4
      route: [S01, S02, S03, S04, S05, S06, S07, S08, S09, S10, S11, S12, S13, S14, S15, S16, S17, S18, S19, S20]
      departure: "09:35:00"
      stops:
        - {station: S01, departure: "09:35:00"}
        - {station: S02, arrival: "09:36:35", departure: "09:37:00"}
        - {station: S03, arrival: "09:38:15", departure: "09:38:40"}
        - {station: S04, arrival: "09:40:00", departure: "09:40:25"}
        - {station: S05, arrival: "09:41:40", departure: "09:42:10"}
        - {station: S06, arrival: "09:43:25", departure: "09:43:50"}
        - {station: S07, arrival: "09:45:10", departure: "09:45:35"}
        - {station: S08, arrival: "09:46:50", departure: "09:47:15"}
        - {station: S09, arrival: "09:48:40", departure: "09:49:05"}
        - {station: S10, arrival: "09:50:30", departure: "09:51:00"}
        - {station: S11, arrival: "09:52:15", departure: "09:52:40"}
        - {station: S12, arrival: "09:53:50", departure: "09:54:15"}
        - {station: S13, arrival: "09:55:35", departure: "09:56:00"}
        - {station: S14, arrival: "09:57:15", departure: "09:57:40"}
        - {station: S15, arrival: "09:58:55", departure: "09:59:25"}
        - {station: S16, arrival: "10:00:45", departure: "10:01:10"}
        - {station: S17, arrival: "10:02:25", departure: "10:02:50"}
        - {station: S18, arrival: "10:04:05", departure: "10:04:30"}
        - {station: S19, arrival: "10:05:50", departure: "10:06:15"}
        - {station: S20, arrival: "10:07:40"}
      repeat: {every_min: 5, until: "16:25:00"}
    # S01 → S20, evening peak, every 2.5 min: 73 trips U0401 … U0473
    - id: U0401
      rolling_stock: metro4
      route: [S01, S02, S03, S04, S05, S06, S07, S08, S09, S10, S11, S12, S13, S14, S15, S16, S17, S18, S19, S20]
      departure: "16:30:00"
      stops:
        - {station: S01, departure: "16:30:00"}
        - {station: S02, arrival: "16:31:35", departure: "16:32:00"}
        - {station: S03, arrival: "16:33:15", departure: "16:33:40"}
        - {station: S04, arrival: "16:35:00", departure: "16:35:25"}
        - {station: S05, arrival: "16:36:40", departure: "16:37:10"}
        - {station: S06, arrival: "16:38:25", departure: "16:38:50"}
        - {station: S07, arrival: "16:40:10", departure: "16:40:35"}
        - {station: S08, arrival: "16:41:50", departure: "16:42:15"}
        - {station: S09, arrival: "16:43:40", departure: "16:44:05"}
        - {station: S10, arrival: "16:45:30", departure: "16:46:00"}
        - {station: S11, arrival: "16:47:15", departure: "16:47:40"}
        - {station: S12, arrival: "16:48:50", departure: "16:49:15"}
        - {station: S13, arrival: "16:50:35", departure: "16:51:00"}
        - {station: S14, arrival: "16:52:15", departure: "16:52:40"}
        - {station: S15, arrival: "16:53:55", departure: "16:54:25"}
        - {station: S16, arrival: "16:55:45", departure: "16:56:10"}
        - {station: S17, arrival: "16:57:25", departure: "16:57:50"}
        - {station: S18, arrival: "16:59:05", departure: "16:59:30"}
        - {station: S19, arrival: "17:00:50", departure: "17:01:15"}
        - {station: S20, arrival: "17:02:40"}
      repeat: {every_min: 2.5, until: "19:30:00"}
    # S01 → S20, evening, every 7.5 min: 32 trips U0501 … U0532
    - id: U0501
      rolling_stock: metro4
      route: [S01, S02, S03, S04, S05, S06, S07, S08, S09, S10, S11, S12, S13, S14, S15, S16, S17, S18, S19, S20]
      departure: "19:37:30"
      stops:
        - {station: S01, departure: "19:37:30"}
        - {station: S02, arrival: "19:39:05", departure: "19:39:30"}
        - {station: S03, arrival: "19:40:45", departure: "19:41:10"}
        - {station: S04, arrival: "19:42:30", departure: "19:42:55"}
        - {station: S05, arrival: "19:44:10", departure: "19:44:40"}
        - {station: S06, arrival: "19:45:55", departure: "19:46:20"}
        - {station: S07, arrival: "19:47:40", departure: "19:48:05"}
        - {station: S08, arrival: "19:49:20", departure: "19:49:45"}
        - {station: S09, arrival: "19:51:10", departure: "19:51:35"}
        - {station: S10, arrival: "19:53:00", departure: "19:53:30"}
        - {station: S11, arrival: "19:54:45", departure: "19:55:10"}
        - {station: S12, arrival: "19:56:20", departure: "19:56:45"}
        - {station: S13, arrival: "19:58:05", departure: "19:58:30"}
        - {station: S14, arrival: "19:59:45", departure: "20:00:10"}
        - {station: S15, arrival: "20:01:25", departure: "20:01:55"}
        - {station: S16, arrival: "20:03:15", departure: "20:03:40"}
        - {station: S17, arrival: "20:04:55", departure: "20:05:20"}
        - {station: S18, arrival: "20:06:35", departure: "20:07:00"}
        - {station: S19, arrival: "20:08:20", departure: "20:08:45"}
        - {station: S20, arrival: "20:10:10"}
      repeat: {every_min: 7.5, until: "23:30:00"}
    # S20 → S01, early morning, every 7.5 min: 12 trips D0101 … D0112
    - id: D0101
      rolling_stock: metro4
      route: [S20, S19, S18, S17, S16, S15, S14, S13, S12, S11, S10, S09, S08, S07, S06, S05, S04, S03, S02, S01]
      departure: "05:30:00"
      stops:
        - {station: S20, departure: "05:30:00"}
        - {station: S19, arrival: "05:31:35", departure: "05:32:00"}
        - {station: S18, arrival: "05:33:20", departure: "05:33:45"}
        - {station: S17, arrival: "05:35:00", departure: "05:35:25"}
        - {station: S16, arrival: "05:36:40", departure: "05:37:05"}
        - {station: S15, arrival: "05:38:25", departure: "05:38:55"}
        - {station: S14, arrival: "05:40:10", departure: "05:40:35"}
        - {station: S13, arrival: "05:41:50", departure: "05:42:15"}
        - {station: S12, arrival: "05:43:30", departure: "05:43:55"}
        - {station: S11, arrival: "05:45:05", departure: "05:45:30"}
        - {station: S10, arrival: "05:46:45", departure: "05:47:15"}
        - {station: S09, arrival: "05:48:40", departure: "05:49:05"}
        - {station: S08, arrival: "05:50:30", departure: "05:50:55"}
        - {station: S07, arrival: "05:52:10", departure: "05:52:35"}
        - {station: S06, arrival: "05:53:55", departure: "05:54:20"}
        - {station: S05, arrival: "05:55:35", departure: "05:56:05"}
        - {station: S04, arrival: "05:57:15", departure: "05:57:40"}
        - {station: S03, arrival: "05:59:05", departure: "05:59:30"}
        - {station: S02, arrival: "06:00:45", departure: "06:01:10"}
        - {station: S01, arrival: "06:02:40"}
      repeat: {every_min: 7.5, until: "06:52:30"}
    # S20 → S01, morning peak, every 2.5 min: 61 trips D0201 … D0261
    - id: D0201
      rolling_stock: metro4
      route: [S20, S19, S18, S17, S16, S15, S14, S13, S12, S11, S10, S09, S08, S07, S06, S05, S04, S03, S02, S01]
      departure: "07:00:00"
      stops:
        - {station: S20, departure: "07:00:00"}
        - {station: S19, arrival: "07:01:35", departure: "07:02:00"}
        - {station: S18, arrival: "07:03:20", departure: "07:03:45"}
        - {station: S17, arrival: "07:05:00", departure: "07:05:25"}
        - {station: S16, arrival: "07:06:40", departure: "07:07:05"}
        - {station: S15, arrival: "07:08:25", departure: "07:08:55"}
        - {station: S14, arrival: "07:10:10", departure: "07:10:35"}
        - {station: S13, arrival: "07:11:50", departure: "07:12:15"}
        - {station: S12, arrival: "07:13:30", departure: "07:13:55"}
        - {station: S11, arrival: "07:15:05", departure: "07:15:30"}
        - {station: S10, arrival: "07:16:45", departure: "07:17:15"}
        - {station: S09, arrival: "07:18:40", departure: "07:19:05"}
        - {station: S08, arrival: "07:20:30", departure: "07:20:55"}
        - {station: S07, arrival: "07:22:10", departure: "07:22:35"}
        - {station: S06, arrival: "07:23:55", departure: "07:24:20"}
        - {station: S05, arrival: "07:25:35", departure: "07:26:05"}
        - {station: S04, arrival: "07:27:15", departure: "07:27:40"}
        - {station: S03, arrival: "07:29:05", departure: "07:29:30"}
        - {station: S02, arrival: "07:30:45", departure: "07:31:10"}
        - {station: S01, arrival: "07:32:40"}
      repeat: {every_min: 2.5, until: "09:30:00"}
    # S20 → S01, off-peak day, every 5 min: 83 trips D0301 … D0383
    - id: D0301
      rolling_stock: metro4
      route: [S20, S19, S18, S17, S16, S15, S14, S13, S12, S11, S10, S09, S08, S07, S06, S05, S04, S03, S02, S01]
      departure: "09:35:00"
      stops:
        - {station: S20, departure: "09:35:00"}
        - {station: S19, arrival: "09:36:35", departure: "09:37:00"}
        - {station: S18, arrival: "09:38:20", departure: "09:38:45"}
        - {station: S17, arrival: "09:40:00", departure: "09:40:25"}
        - {station: S16, arrival: "09:41:40", departure: "09:42:05"}
        - {station: S15, arrival: "09:43:25", departure: "09:43:55"}
        - {station: S14, arrival: "09:45:10", departure: "09:45:35"}
        - {station: S13, arrival: "09:46:50", departure: "09:47:15"}
        - {station: S12, arrival: "09:48:30", departure: "09:48:55"}
        - {station: S11, arrival: "09:50:05", departure: "09:50:30"}
        - {station: S10, arrival: "09:51:45", departure: "09:52:15"}
        - {station: S09, arrival: "09:53:40", departure: "09:54:05"}
        - {station: S08, arrival: "09:55:30", departure: "09:55:55"}
        - {station: S07, arrival: "09:57:10", departure: "09:57:35"}
        - {station: S06, arrival: "09:58:55", departure: "09:59:20"}
        - {station: S05, arrival: "10:00:35", departure: "10:01:05"}
        - {station: S04, arrival: "10:02:15", departure: "10:02:40"}
        - {station: S03, arrival: "10:04:05", departure: "10:04:30"}
        - {station: S02, arrival: "10:05:45", departure: "10:06:10"}
        - {station: S01, arrival: "10:07:40"}
      repeat: {every_min: 5, until: "16:25:00"}
    # S20 → S01, evening peak, every 2.5 min: 73 trips D0401 … D0473
    - id: D0401
      rolling_stock: metro4
      route: [S20, S19, S18, S17, S16, S15, S14, S13, S12, S11, S10, S09, S08, S07, S06, S05, S04, S03, S02, S01]
      departure: "16:30:00"
      stops:
        - {station: S20, departure: "16:30:00"}
        - {station: S19, arrival: "16:31:35", departure: "16:32:00"}
        - {station: S18, arrival: "16:33:20", departure: "16:33:45"}
        - {station: S17, arrival: "16:35:00", departure: "16:35:25"}
        - {station: S16, arrival: "16:36:40", departure: "16:37:05"}
        - {station: S15, arrival: "16:38:25", departure: "16:38:55"}
        - {station: S14, arrival: "16:40:10", departure: "16:40:35"}
        - {station: S13, arrival: "16:41:50", departure: "16:42:15"}
        - {station: S12, arrival: "16:43:30", departure: "16:43:55"}
        - {station: S11, arrival: "16:45:05", departure: "16:45:30"}
        - {station: S10, arrival: "16:46:45", departure: "16:47:15"}
        - {station: S09, arrival: "16:48:40", departure: "16:49:05"}
        - {station: S08, arrival: "16:50:30", departure: "16:50:55"}
        - {station: S07, arrival: "16:52:10", departure: "16:52:35"}
        - {station: S06, arrival: "16:53:55", departure: "16:54:20"}
        - {station: S05, arrival: "16:55:35", departure: "16:56:05"}
        - {station: S04, arrival: "16:57:15", departure: "16:57:40"}
        - {station: S03, arrival: "16:59:05", departure: "16:59:30"}
        - {station: S02, arrival: "17:00:45", departure: "17:01:10"}
        - {station: S01, arrival: "17:02:40"}
      repeat: {every_min: 2.5, until: "19:30:00"}
    # S20 → S01, evening, every 7.5 min: 32 trips D0501 … D0532
    - id: D0501
      rolling_stock: metro4
      route: [S20, S19, S18, S17, S16, S15, S14, S13, S12, S11, S10, S09, S08, S07, S06, S05, S04, S03, S02, S01]
      departure: "19:37:30"
      stops:
        - {station: S20, departure: "19:37:30"}
        - {station: S19, arrival: "19:39:05", departure: "19:39:30"}
        - {station: S18, arrival: "19:40:50", departure: "19:41:15"}
        - {station: S17, arrival: "19:42:30", departure: "19:42:55"}
        - {station: S16, arrival: "19:44:10", departure: "19:44:35"}
        - {station: S15, arrival: "19:45:55", departure: "19:46:25"}
        - {station: S14, arrival: "19:47:40", departure: "19:48:05"}
        - {station: S13, arrival: "19:49:20", departure: "19:49:45"}
        - {station: S12, arrival: "19:51:00", departure: "19:51:25"}
        - {station: S11, arrival: "19:52:35", departure: "19:53:00"}
        - {station: S10, arrival: "19:54:15", departure: "19:54:45"}
        - {station: S09, arrival: "19:56:10", departure: "19:56:35"}
        - {station: S08, arrival: "19:58:00", departure: "19:58:25"}
        - {station: S07, arrival: "19:59:40", departure: "20:00:05"}
        - {station: S06, arrival: "20:01:25", departure: "20:01:50"}
        - {station: S05, arrival: "20:03:05", departure: "20:03:35"}
        - {station: S04, arrival: "20:04:45", departure: "20:05:10"}
        - {station: S03, arrival: "20:06:35", departure: "20:07:00"}
        - {station: S02, arrival: "20:08:15", departure: "20:08:40"}
        - {station: S01, arrival: "20:10:10"}
      repeat: {every_min: 7.5, until: "23:30:00"}
  # The fleet: every trip belongs to one circulation. A unit reverses at S01 or S20
  # (turnback stations) after ≥ 3 min (estimate: driver changes ends), taking the
  # latest-arriving free unit; a layover over 30 min ends the circulation (the unit goes
  # to a siding), and the next piece of the same unit has the next suffix. 30 units
  # cover the peaks; unitNN.2 is the same unit after the midday pause.
  circulations:
    - {id: unit01.1, min_turnaround_s: 180,
       services: [U0101, D0106, U0111, D0210, U0225, D0240, U0255]}
    - {id: unit01.2, min_turnaround_s: 180,
       services: [D0407, U0422, D0437, U0452, D0467, U0503, D0508, U0513, D0518,
                 U0523, D0528]}
    - {id: unit02.1, min_turnaround_s: 180,
       services: [D0101, U0106, D0111, U0210, D0225, U0240, D0255]}
    - {id: unit02.2, min_turnaround_s: 180,
       services: [U0407, D0422, U0437, D0452, U0467, D0503, U0508, D0513, U0518,
                 D0523, U0528]}
    - {id: unit03.1, min_turnaround_s: 180,
       services: [U0102, D0107, U0112, D0213, U0228, D0243, U0258, D0306, U0314,
                 D0322, U0330, D0338, U0346, D0354, U0362, D0370, U0378, D0404,
                 U0419, D0434, U0449, D0464, U0502, D0507, U0512, D0517, U0522,
                 D0527, U0532]}
    - {id: unit04.1, min_turnaround_s: 180,
       services: [D0102, U0107, D0112, U0213, D0228, U0243, D0258, U0306, D0314,
                 U0322, D0330, U0338, D0346, U0354, D0362, U0370, D0378, U0404,
                 D0419, U0434, D0449, U0464, D0502, U0507, D0512, U0517, D0522,
                 U0527, D0532]}
    - {id: unit05.1, min_turnaround_s: 180,
       services: [U0103, D0108, U0201, D0216, U0231, D0246, U0261, D0308, U0316,
                 D0324, U0332, D0340, U0348, D0356, U0364, D0372, U0380, D0408,
                 U0423, D0438, U0453, D0468]}
    - {id: unit06.1, min_turnaround_s: 180,
       services: [D0103, U0108, D0201, U0216, D0231, U0246, D0261, U0308, D0316,
                 U0324, D0332, U0340, D0348, U0356, D0364, U0372, D0380, U0408,
                 D0423, U0438, D0453, U0468]}
    - {id: unit07.1, min_turnaround_s: 180,
       services: [U0104, D0109, U0204, D0219, U0234, D0249]}
    - {id: unit07.2, min_turnaround_s: 180,
       services: [U0413, D0428, U0443, D0458, U0473, D0505, U0510, D0515, U0520,
                 D0525, U0530]}
    - {id: unit08.1, min_turnaround_s: 180,
       services: [D0104, U0109, D0204, U0219, D0234, U0249]}
    - {id: unit08.2, min_turnaround_s: 180,
       services: [D0413, U0428, D0443, U0458, D0473, U0505, D0510, U0515, D0520,
                 U0525, D0530]}
    - {id: unit09.1, min_turnaround_s: 180,
       services: [U0105, D0110, U0207, D0222, U0237, D0252, U0303, D0311, U0319,
                 D0327, U0335, D0343, U0351, D0359, U0367, D0375, U0383, D0414,
                 U0429, D0444, U0459]}
    - {id: unit10.1, min_turnaround_s: 180,
       services: [D0105, U0110, D0207, U0222, D0237, U0252, D0303, U0311, D0319,
                 U0327, D0335, U0343, D0351, U0359, D0367, U0375, D0383, U0414,
                 D0429, U0444, D0459]}
    - {id: unit11.1, min_turnaround_s: 180,
       services: [U0202, D0217, U0232, D0247]}
    - {id: unit11.2, min_turnaround_s: 180,
       services: [U0415, D0430, U0445, D0460]}
    - {id: unit12.1, min_turnaround_s: 180,
       services: [D0202, U0217, D0232, U0247]}
    - {id: unit12.2, min_turnaround_s: 180,
       services: [D0415, U0430, D0445, U0460]}
    - {id: unit13.1, min_turnaround_s: 180,
       services: [U0203, D0218, U0233, D0248, U0301, D0309, U0317, D0325, U0333,
                 D0341, U0349, D0357, U0365, D0373, U0381, D0410, U0425, D0440,
                 U0455, D0470, U0504, D0509, U0514, D0519, U0524, D0529]}
    - {id: unit14.1, min_turnaround_s: 180,
       services: [D0203, U0218, D0233, U0248, D0301, U0309, D0317, U0325, D0333,
                 U0341, D0349, U0357, D0365, U0373, D0381, U0410, D0425, U0440,
                 D0455, U0470, D0504, U0509, D0514, U0519, D0524, U0529]}
    - {id: unit15.1, min_turnaround_s: 180,
       services: [U0205, D0220, U0235, D0250, U0302, D0310, U0318, D0326, U0334,
                 D0342, U0350, D0358, U0366, D0374, U0382, D0412, U0427, D0442,
                 U0457, D0472]}
    - {id: unit16.1, min_turnaround_s: 180,
       services: [D0205, U0220, D0235, U0250, D0302, U0310, D0318, U0326, D0334,
                 U0342, D0350, U0358, D0366, U0374, D0382, U0412, D0427, U0442,
                 D0457, U0472]}
    - {id: unit17.1, min_turnaround_s: 180,
       services: [U0206, D0221, U0236, D0251]}
    - {id: unit17.2, min_turnaround_s: 180,
       services: [U0411, D0426, U0441, D0456, U0471]}
    - {id: unit18.1, min_turnaround_s: 180,
       services: [D0206, U0221, D0236, U0251]}
    - {id: unit18.2, min_turnaround_s: 180,
       services: [D0411, U0426, D0441, U0456, D0471]}
    - {id: unit19.1, min_turnaround_s: 180,
       services: [U0208, D0223, U0238, D0253]}
    - {id: unit19.2, min_turnaround_s: 180,
       services: [U0409, D0424, U0439, D0454, U0469]}
    - {id: unit20.1, min_turnaround_s: 180,
       services: [D0208, U0223, D0238, U0253]}
    - {id: unit20.2, min_turnaround_s: 180,
       services: [D0409, U0424, D0439, U0454, D0469]}
    - {id: unit21.1, min_turnaround_s: 180,
       services: [U0209, D0224, U0239, D0254, U0304, D0312, U0320, D0328, U0336,
                 D0344, U0352, D0360, U0368, D0376, U0401, D0416, U0431, D0446,
                 U0461, D0501, U0506, D0511, U0516, D0521, U0526, D0531]}
    - {id: unit22.1, min_turnaround_s: 180,
       services: [D0209, U0224, D0239, U0254, D0304, U0312, D0320, U0328, D0336,
                 U0344, D0352, U0360, D0368, U0376, D0401, U0416, D0431, U0446,
                 D0461, U0501, D0506, U0511, D0516, U0521, D0526, U0531]}
    - {id: unit23.1, min_turnaround_s: 180,
       services: [U0211, D0226, U0241, D0256, U0305, D0313, U0321, D0329, U0337,
                 D0345, U0353, D0361, U0369, D0377, U0402, D0417, U0432, D0447,
                 U0462]}
    - {id: unit24.1, min_turnaround_s: 180,
       services: [D0211, U0226, D0241, U0256, D0305, U0313, D0321, U0329, D0337,
                 U0345, D0353, U0361, D0369, U0377, D0402, U0417, D0432, U0447,
                 D0462]}
    - {id: unit25.1, min_turnaround_s: 180,
       services: [U0212, D0227, U0242, D0257]}
    - {id: unit25.2, min_turnaround_s: 180,
       services: [U0405, D0420, U0435, D0450, U0465]}
    - {id: unit26.1, min_turnaround_s: 180,
       services: [D0212, U0227, D0242, U0257]}
    - {id: unit26.2, min_turnaround_s: 180,
       services: [D0405, U0420, D0435, U0450, D0465]}
    - {id: unit27.1, min_turnaround_s: 180,
       services: [U0214, D0229, U0244, D0259]}
    - {id: unit27.2, min_turnaround_s: 180,
       services: [U0403, D0418, U0433, D0448, U0463]}
    - {id: unit28.1, min_turnaround_s: 180,
       services: [D0214, U0229, D0244, U0259]}
    - {id: unit28.2, min_turnaround_s: 180,
       services: [D0403, U0418, D0433, U0448, D0463]}
    - {id: unit29.1, min_turnaround_s: 180,
       services: [U0215, D0230, U0245, D0260, U0307, D0315, U0323, D0331, U0339,
                 D0347, U0355, D0363, U0371, D0379, U0406, D0421, U0436, D0451,
                 U0466]}
    - {id: unit30.1, min_turnaround_s: 180,
       services: [D0215, U0230, D0245, U0260, D0307, U0315, D0323, U0331, D0339,
                 U0347, D0355, U0363, D0371, U0379, D0406, U0421, D0436, U0451,
                 D0466]}
