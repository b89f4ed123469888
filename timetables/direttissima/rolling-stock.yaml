# Direttissima: rolling stock (part of ../direttissima.yaml).
#
# ETR1000 / Frecciarossa 1000 (Hitachi Rail–Bombardier "Zefiro V300"), one 8-car unit,
# running on 3 kV DC. Sources: ../shared/notes/train-dynamics.md (published data),
# seed 000 (Pugi et al., ETR1000 on the Firenze–Roma Direttissima) and the OSRD
# high-speed resistance set quoted in the notes. "estimate" = not published.
rolling_stock:
  etr1000:
    name: ETR1000 Frecciarossa 1000 (8 cars, 3 kV DC mode)
    source: >-
      train-dynamics.md (202 m, 454 t tare / 501 t in service, 370 kN, 6.9 MW at 3 kV DC,
      0.7 m/s² acceleration, 1.2 m/s² deceleration); seed 000 (electric brake ~5 MW,
      Muller adhesion, 3900 V regeneration limit, effort lag); OSRD high-speed Davis
      set per kg (notes) × 501 t; the rest are estimates marked in the file
    tare_mass_t: 454           # published (notes): ~454 t empty
    load_mass_t: 47            # published (notes): ~501 t in service → 47 t of passengers
    length_m: 202              # published (notes)
    rotating_mass_factor: 1.04 # OSRD test set (notes): inertia coefficient 1.04
    max_speed_kmh: 300         # published: 300 km/h (the DD itself is limited to 250 km/h)
    # Davis per kg from the OSRD high-speed set (notes), × 501 000 kg in service:
    #   A = 0.0076 N/kg, B = 0.0002736 N/kg per m/s, C = 0.000014256 N/kg per (m/s)².
    # Gives 48 kN at 250 km/h (3.3 MW) and 65 kN at 300 km/h.
    davis:
      a_n: 3807.6              # 0.0076 × 501000
      b_n_per_m_per_s: 137.07  # 0.0002736 × 501000
      c_n_per_m_per_s2: 7.1423 # 0.000014256 × 501000
    traction:
      # 370 kN starting effort (published) up to 67.1 km/h, where 370 kN × v = 6.9 MW;
      # above it the effort falls as P/v (the table points are 6.9 MW / v; max_power_w
      # caps the straight lines between them). Check: (370 kN − A)/(501 t × 1.04)
      # = 0.70 m/s², the published starting acceleration.
      effort:
        speed_kmh: [0, 67.1, 80, 100, 120, 150, 200, 250, 300]
        force_kn: [370, 370, 310.5, 248.4, 207.0, 165.6, 124.2, 99.4, 82.8]
      max_power_w: 6.9e6       # published (notes): 6.9 MW at 3 kV DC, taken as at the wheel (estimate: wheel vs pantograph not stated)
      motored_weight_share: 0.5  # estimate: distributed traction, half of the 32 axles motored
    braking:
      electric:
        # ~5 MW maximum electric braking power on 3 kV DC (seed 000); 300 kN below 60 km/h
        # (estimate: 0.58 m/s² on its own), fading to 0 below 10 km/h (estimate).
        effort:
          speed_kmh: [0, 10, 60, 100, 150, 200, 250, 300]
          force_kn: [0, 300, 300, 180, 120, 90, 72, 60]
        max_power_w: 5.0e6     # seed 000: "the maximum braking power is about 5 MW"
      pneumatic:
        service_deceleration_m_per_s2: 0.9   # estimate
        emergency_deceleration_m_per_s2: 1.2 # published (notes): 1.2 m/s² deceleration
      blending: electric_first   # seed 000: the blending maximises the electric share
      service_deceleration_m_per_s2: 0.5     # estimate: comfortable HS stopping (cf. seed 000's ~50 % request)
    adhesion:
      model: muller            # seed 000 eq. 3
      mu0: 0.30                # estimate: dry rail
      k_per_kmh: 0.008         # seed 000 gives K = 0.005–0.011; mid value chosen (estimate)
    effort_time_constant_s: 1.5  # estimate: seed 000 uses a first-order filter, value not given
    efficiency:
      mechanical: 0.97         # estimate: gearbox
      electrical:              # estimate: converter + motor, worse at part load (seed 000: depends on current)
        current_a: [0, 300, 1000, 2600]
        efficiency: [0.80, 0.88, 0.93, 0.94]
    auxiliary_power_w: 300000  # estimate: HVAC, lighting, compressors of 8 cars ("a few hundred kW")
    max_regen_voltage_v: 3900  # seed 000: regeneration limited at 3900 V (= EN 50163 Umax2)
    traction_current_limitation:
      # estimate: principle of EN 50388 (less power as the voltage falls); the breakpoints
      # are assumptions, not the train's certified curve: full power down to 2700 V (the
      # TSI mean useful voltage for conventional 3 kV lines), nothing below 1800 V
      # (between EN 50163 Umin2 = 1000 V and Umin1 = 2000 V).
      voltage_v: [1800, 2200, 2700]
      power_fraction: [0.0, 0.4, 1.0]
