# The same actuator built from its physics: eqs. (1)-(4) with the Table 2 parameters of the
# paper (seed/000). m*g*h is not printed; 9.176e4 N*m reproduces eq. (5).
name: antiroll_bar_physical
description: Hydraulic anti-roll-bar actuator from eqs. (1)-(4) and Table 2.
plant:
  physical:
    model: antiroll_bar_actuator
    parameters:
      beta_e: 6.89e6      # N/m^2, effective bulk modulus
      A_p: 0.0123         # m^2, piston area
      C: 10000.0          # N s/m, damper coefficient
      d_a: 0.215          # m
      d_d: 0.23           # m
      d_s: 0.535          # m
      d_T: 0.93           # m, half-track width
      I_arb: 6.10         # kg m^2
      I_p: 9500.0         # kg m^2
      k_s: 2.37e5         # N/m
      K_arb: 1.02e6       # N m/rad
      K_h: 1.1033e7       # N/m
      K_pe: 4.21e-11      # (m^3/s)/(N/m^2)
      K_x: 2.5            # (m^3/s)/m
      L: 0.552            # m
      M_t: 65.9816        # kg
      B_p: 539.6201
      P_s: 210.0          # bar
      V_t: 0.0014         # m^3
      mgh: 9.176e4        # N m, not printed in the paper
      transducer_ratio: false
reduction:
  order: 2
  criterion: l1
  ga:
    seed: 1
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
paper:
  source: "seed/000, sections 4-5"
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
    - quantity: control.designs.paper.simulation.hom.nominal.signals.roll_moment[-1]
      label: "roll moment, steady state (HOM, paper design)"
      printed: 105
      unit: "N·m"
      source: "Fig. 6(e)"
      note: "the paper-mode loop is unstable on the HOM: its values diverge"
    - quantity: control.designs.robust.simulation.hom.nominal.signals.roll_moment[-1]
      label: "roll moment, steady state (HOM, robust design)"
      printed: 105
      unit: "N·m"
      source: "Fig. 6(e)"
    - quantity: control.designs.paper.simulation.hom.nominal.signals.actuator_extension[-1]
      label: "actuator extension, steady state (HOM, paper design)"
      printed: 0.022
      unit: "m"
      source: "Fig. 6(f)"
      note: "the paper-mode loop is unstable on the HOM: its values diverge"
    - quantity: control.designs.robust.simulation.hom.nominal.signals.actuator_extension[-1]
      label: "actuator extension, steady state (HOM, robust design)"
      printed: 0.022
      unit: "m"
      source: "Fig. 6(f)"
    - quantity: control.designs.paper.simulation.hom.disturbed.signals.roll_moment
      label: "roll moment, peak with disturbance (HOM, paper design)"
      printed: 1.4e5
      unit: "N·m"
      source: "Fig. 7(e)"
      statistic: peak
      note: "the paper-mode loop is unstable on the HOM: its values diverge"
    - quantity: control.designs.robust.simulation.hom.disturbed.signals.roll_moment
      label: "roll moment, peak with disturbance (HOM, robust design)"
      printed: 1.4e5
      unit: "N·m"
      source: "Fig. 7(e)"
      statistic: peak
    - quantity: control.designs.paper.simulation.hom.disturbed.signals.roll_moment[-1]
      label: "roll moment, steady with disturbance (HOM, paper design)"
      printed: 1.22e5
      unit: "N·m"
      source: "Fig. 7(e)"
      note: "the paper-mode loop is unstable on the HOM: its values diverge"
    - quantity: control.designs.robust.simulation.hom.disturbed.signals.roll_moment[-1]
      label: "roll moment, steady with disturbance (HOM, robust design)"
      printed: 1.22e5
      unit: "N·m"
      source: "Fig. 7(e)"
    - quantity: control.designs.paper.simulation.hom.disturbed.signals.actuator_extension
      label: "actuator extension, peak with disturbance (HOM, paper design)"
      printed: 0.0275
      unit: "m"
      source: "Fig. 7(f)"
      statistic: peak
      note: "the paper-mode loop is unstable on the HOM: its values diverge"
    - quantity: control.designs.robust.simulation.hom.disturbed.signals.actuator_extension
      label: "actuator extension, peak with disturbance (HOM, robust design)"
      printed: 0.0275
      unit: "m"
      source: "Fig. 7(f)"
      statistic: peak
    - quantity: control.designs.paper.simulation.hom.disturbed.signals.actuator_extension[-1]
      label: "actuator extension, steady with disturbance (HOM, paper design)"
      printed: 0.0255
      unit: "m"
      source: "Fig. 7(f)"
      note: "the paper-mode loop is unstable on the HOM: its values diverge"
    - quantity: control.designs.robust.simulation.hom.disturbed.signals.actuator_extension[-1]
      label: "actuator extension, steady with disturbance (HOM, robust design)"
      printed: 0.0255
      unit: "m"
      source: "Fig. 7(f)"
