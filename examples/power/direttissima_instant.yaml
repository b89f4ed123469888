# One instant on the Direttissima (timetables/direttissima.yaml): the scenario's own line
# and power-supply parts, included as they are, and four trains placed by hand. The same
# file with `in_service: false` on a substation of a copied power part is an N-1 case.
# The parts live outside this folder: solve it with
#   netsim power solve --allow-include-outside examples/power/direttissima_instant.yaml
include:
  - ../../timetables/direttissima/line.yaml    # gives the tracks, their length and U_n
  - ../../timetables/direttissima/power.yaml   # the power_supply section
trains:
  - {id: FR9501, track: "1", chainage_m: 42000, power_w: 6.9e6}
  - {id: FR9502, track: "2", chainage_m: 47000, power_w: -4.0e6}
  - {id: FR9503, track: "1", chainage_m: 130500, power_w: 5.0e6}
  - {id: FR9504, track: "2", chainage_m: 201000, power_w: 6.9e6}
