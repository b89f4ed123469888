# Seed 000 (Pugi et al.), Fig. 11 and 13: the braking manoeuvre of pugi-braking-request.yaml
# with the braking position across the span SSE05-SSE06 (0 = at SSE05, 1 = at SSE06) x the
# braking request, without (6000 V, never reached) and with the 3900 V regeneration limit:
# the map of the pantograph voltage peak. A coarse grid (9 positions x 5 requests x 3
# limits = 135 runs, ~65 s on 2 workers); refine the ranges for a smoother map.
name: pugi-braking-position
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
    range: {from: 0.0, to: 1.0, step: 0.125}
  - path: braking_request
    values: [0.1, 0.2, 0.4, 0.7, 1.0]
