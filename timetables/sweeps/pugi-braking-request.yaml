# Seed 000 (Pugi et al.), Fig. 8-10 and 12: one ETR1000 on the Direttissima, full traction
# from standstill to 70 m/s, coasting, braking from mid-span between SSE05 and SSE06 with
# a braking request of 10 %-100 % of the maximum braking effort until standstill; every
# step solves the 3 kV network (all 16 substations). Without the regeneration limit
# (6000 V: never reached, the "no limit" of Fig. 8) and with the 3900 V limit (Fig. 12).
# As in seed 000: ~5 MW maximum electric braking power (the scenario's ETR1000), blending
# that maximises the electric share, substations as real voltage generators (reversible:
# they take regeneration back; `reversible_substations`), on-board resistors for what the
# line refuses (5 MW, estimate: the seed gives no rating). 3 limits x 10 requests = 30
# runs, ~20 s on 2 workers.
name: pugi-braking-request
study: braking-manoeuvre
scenario: ../direttissima.yaml
step_s: 0.5
manoeuvre:
  rolling_stock: etr1000
  track: "1"
  span: {from: SSE05, to: SSE06}   # 67.5 km -> 85 km
  start_m: 52000                   # standstill 15.5 km before the span: 70 m/s before it
  target_speed_m_per_s: 70
parameters:
  - path: rolling_stock.etr1000.braking.electric.rheostat_max_power_w
    values: [5.0e6]
  # the supply's limit and the train's own (the train's wins: both set): 6000 V = no
  # limit (never reached), 3900 V = seed 000's, 3750 V = a sensitivity value, not the
  # seed's: our peak stays below 3790 V, so only 3750 V binds (docs/validation.md)
  - zip:
      - {path: power_supply.max_voltage_v, values: [6000, 3900, 3750]}
      - {path: rolling_stock.etr1000.max_regen_voltage_v, values: [6000, 3900, 3750]}
  - path: braking_position
    values: [0.5]
  - path: braking_request
    range: {from: 0.1, to: 1.0, step: 0.1}
