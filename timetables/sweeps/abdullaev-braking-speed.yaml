# Seed 001 (Abdullaev et al. 2024), Fig. 3-4: braking distance and time against initial
# speed for the Stadler KISS of Table 2, with the existing (1+gamma = 1.084) and the
# innovative (1.041) traction transmission; the interval method of the paper, through
# netsim's braking calculator (netsim brake). 2 x 15 runs of a few milliseconds each.
name: abdullaev-braking-speed
study: braking-curve
case: ../braking/kiss-table2-existing.yaml
parameters:
  - path: rotating_mass_factor
    values: [1.084, 1.041]
  - path: from_kmh
    range: {from: 20, to: 160, step: 10}
