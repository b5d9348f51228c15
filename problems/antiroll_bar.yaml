# The paper's problem: seed/000 ("Optimized GA reduced order model based RST roll control of
# anti-roll bar"), eq. (5) coefficients, Table 1 GA settings, Te = 0.1 s (section 4.1).
name: antiroll_bar
description: >
  8th-order hydraulic anti-roll-bar actuator (eq. 5) reduced to 2nd order by L1 model
  reduction, then digital RST pole placement at Te = 0.1 s.
plant:
  transfer_function:
    num: [1.135e4, 1.135e7, 1.897e9, 1.897e12]
    den: [1, 122.1, 2.175e5, 2.421e7, 8.836e8, 4.288e9, 1.046e11, 1.167e11, 3.271e10]
reduction:
  order: 2
  criterion: l1
  ga:                      # Table 1
    population: 150
    generations: 1500
    elite: 10
    crossover_fraction: 0.8
    mutation_rate: 0.02
    selection: roulette
    crossover: scattered
    mutation: gaussian
    stall_generations: 1500
    seed: 1
  refine:
    enabled: true
  published:
    paper:
      num: [-1.848, 21.17]
      den: [1, 1.293, 0.3648]
      label: "paper ROM eq. (9)"
      error: 4.7147225
      criterion: l1
      source: "paper eq. (9); L1 error as printed in section 3.3"
control:
  sampling_time: 0.1
  delay: 0
  designs:
    paper:                 # section 4.2 exactly: on the paper's ROM, eq. (9), discretised by studio
      type: pole_placement
      model: paper
      closed_loop:
        plant_poles: true  # P = A (1 - 0.5 q^-1)
        auxiliary: [0.5]
      integrator: true     # H_S = 1 - q^-1
      tracking:
        reference_model:   # Am = (1 - 0.8187 q^-1)(1 - 0.5 q^-1), Bm = Am(1)
          poles: [0.8187, 0.5]
    studio:                # the same specification on studio's hybrid ROM
      type: pole_placement
      model: rom
      closed_loop:
        plant_poles: true  # P = A (1 - 0.5 q^-1)
        auxiliary: [0.5]
      integrator: true     # H_S = 1 - q^-1
      tracking:
        reference_model:   # Am = (1 - 0.8187 q^-1)(1 - 0.5 q^-1), Bm = Am(1)
          poles: [0.8187, 0.5]
    printed:               # the R, S, T printed in section 4.2, analysed as given
      type: given
      model: paper
      R: [2.6357, -4.9599, 2.3328]
      S: [1, -0.4539, -0.5461]
      T: [5.2715, -12.5556, 9.6255, -2.3328]
      tracking:
        reference_model:
          poles: [0.8187, 0.5]
      bezout_against: paper
      source: "paper section 4.2"
    robust:                # Youla-Kucera refinement of the studio design, cvxpy + Clarabel
      type: robust
      central: studio
      fir_length: 6
      modulus_margin: 0.5
      delay_margin: 0.1
      hom_robustness: true
      tracking:            # the paper's reference model, with Bm notched at the HOM's
        reference_model:   # lightly damped mode (11.08 rad/s, hom.modes) the ROM lacks
          poles: [0.8187, 0.5]
        notch_frequencies: [11.08]
simulation:
  duration: 10.0
  reference: 1.0
  disturbance:
    time: 5.0
    size: 0.1
paper:
  source: "seed/000, section 4.1"
  discrete_hom:            # G(z), descending powers of z, printed a7..a0 and 1, b7..b0
    num: [0.00442, 0.07371, 0.1494, 0.1155, 0.05587, 0.008015, 7.793e-5, 8.359e-8]
    den: [1, -2.093, 2.088, -1.453, 0.6484, -0.5521, 0.3659, 0.0024, 4.98e-6]
  discrete_rom:
    num: [-0.07184, 0.2704]
    den: [1, -1.875, 0.8787]
  closed_loop_polynomial: [1, -2.3818, 1.8260, -0.4425]   # section 4.2, as printed
  claims:                  # every printed number against studio's own (paths into results.json)
    - quantity: reduction.baselines.paper.error
      label: "L1 error of the paper's ROM, eq. (9)"
      printed: 4.7147225
      source: "section 3.3"
      tolerance: 1.0e-4
      note: "studio's value is the accurate L1 of eq. (9): the paper integrated with a coarse trapezoid"
    - quantity: reduction.hybrid.error
      label: "L1 error, best ROM found (hybrid)"
      printed: 4.7147225
      source: "section 3.3"
      tolerance: 1.0e-4
      note: "below the printed figure: studio's hybrid ROM beats the paper's"
    - quantity: reduction.norms.paper.steady_state_error
      label: "steady-state error G(0) - Gr(0) of eq. (9)"
      printed: 0.050
      source: "section 3.3"
      note: "the printed 0.050 does not follow from eq. (9)"
    - quantity: discrete.hom.num[1:]
      label: "ZOH HOM numerator, b7 .. b0"
      printed: [0.00442, 0.07371, 0.1494, 0.1155, 0.05587, 0.008015, 7.793e-5, 8.359e-8]
      source: "section 4.1"
    - quantity: discrete.hom.den
      label: "ZOH HOM denominator"
      printed: [1, -2.093, 2.088, -1.453, 0.6484, -0.5521, 0.3659, 0.0024, 4.98e-6]
      source: "section 4.1"
    - quantity: discrete.rom.paper.num.studio
      label: "ZOH of eq. (9), numerator"
      printed: [-0.07184, 0.2704]
      source: "section 4.1"
    - quantity: discrete.rom.paper.den.studio
      label: "ZOH of eq. (9), denominator"
      printed: [1, -1.875, 0.8787]
      source: "section 4.1"
    - quantity: control.designs.paper.P
      label: "P = A (1 - 0.5 q^-1), coefficients"
      printed: [1, -2.3818, 1.8260, -0.4425]
      source: "section 4.2"
      tolerance: 1.0e-3
      note: "the printed P is not the product of the printed A and (1 - 0.5 q^-1)"
    - quantity: control.designs.paper.R
      label: "R, printed against computed"
      printed: [2.6357, -4.9599, 2.3328]
      source: "section 4.2"
    - quantity: control.designs.paper.S
      label: "S, printed against computed"
      printed: [1, -0.4539, -0.5461]
      source: "section 4.2"
    - quantity: control.designs.paper.T
      label: "T, printed against computed"
      printed: [5.2715, -12.5556, 9.6255, -2.3328]
      source: "section 4.2"
    - quantity: control.designs.printed.bezout_against.residual
      label: "Bezout residual of the printed R, S (max |A S + B R - P|)"
      printed: 0
      source: "section 4.2 (R, S are said to solve eq. (11))"
      tolerance: 1.0e-3
      note: "the printed R, S do not satisfy the paper's own Bezout equation"
    - quantity: control.designs.paper.bezout_residual
      label: "Bezout residual of the computed R, S"
      printed: 0
      source: "eq. (11)"
      tolerance: 1.0e-9
    - quantity: control.designs.paper.margins.hom.stable
      label: "paper-mode controller stabilises the discretised HOM"
      printed: true
      source: "section 5 (the HOM loop is simulated as working)"
    - quantity: control.designs.printed.margins.hom.stable
      label: "printed controller stabilises the discretised HOM"
      printed: true
      source: "section 5"
    - quantity: control.designs.paper.simulation.rom.nominal.metrics.settling_time
      label: "settling time (2 %), paper-mode design on the ROM"
      printed: 1.5
      unit: s
      source: "section 5, 'second order damped response in 15 samples'"
    - quantity: control.designs.paper.simulation.rom.disturbed.metrics.disturbance_rejection_time
      label: "disturbance rejection time, paper-mode design on the ROM"
      printed: 0.6
      unit: s
      source: "Fig. 7(a)"
    - quantity: control.designs.paper.simulation.hom.disturbed.metrics.disturbance_rejection_time
      label: "disturbance rejection time, paper-mode design on the HOM"
      printed: 2.5
      unit: s
      source: "Fig. 7(a)"
      note: "null when the loop never settles (unstable or oscillating)"
