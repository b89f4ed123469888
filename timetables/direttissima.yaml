# Direttissima Firenze–Roma: the Italian 3 kV DC high-speed line, a day of ETR1000
# (Frecciarossa 1000) services.
#
# The line of seed 000 (Pugi et al., "Development and validation of a model for the
# optimization of regenerative braking of high speed trains": ETR1000 on the Firenze–Roma
# "Direttissima", ~250 km, 3 kV DC, 3900 V regeneration limit). Firenze S.M.N. →
# Campo di Marte → Rovezzano → Valdarno Nord/Sud interconnections → Arezzo → Chiusi →
# Orvieto → Orte → Settebagni → Roma Tiburtina → Roma Termini; ~256 km of double
# track, 250 km/h on most of it, 16 substations at 3600 V no-load 15.5–17.5 km apart
# with paralleling posts midway.
#
# The scenario is split into parts (one section each) to keep it readable:
#   direttissima/line.yaml           stations, gradients, curves, speed limits, signals
#   direttissima/rolling-stock.yaml  ETR1000
#   direttissima/power.yaml          catenary, substations, paralleling posts
#   direttissima/timetable.yaml      134 trips 06:00–23:00 and four unit circulations
# Every number carries a comment with its source: "published" (train-dynamics.md,
# dc-traction-power.md, the seeds) or "estimate".
name: direttissima
description: >-
  Firenze S.M.N. – Roma Termini over the Direttissima, 3 kV DC, 256 km double track,
  16 substations and 15 paralleling posts; 134 ETR1000 trips 06:00–23:00 both ways.
include:
  - direttissima/line.yaml
  - direttissima/rolling-stock.yaml
  - direttissima/power.yaml
  - direttissima/timetable.yaml
simulation:
  start: "05:45"        # a quarter of an hour before the first departure (06:00)
  end: "24:30"          # the last train (FR9632, 22:45 from Roma) arrives at 00:06
  step_s: 1.0           # estimate: 1 s is fine for 250 km/h (69 m per step)
