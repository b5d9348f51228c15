# The uncertain actuator of antiroll_bar_uncertain.yaml, with every design's worst case over the
# whole uncertainty box (uncertainty.worst_case): certified bounds in ball arithmetic, the critical
# actuator, its Nyquist curve and the modulus-margin map in the report (issue 25).
name: antiroll_bar_worst_case
description: >
  The anti-roll-bar actuator of antiroll_bar_uncertain.yaml (m.g.h +-30 %, beta_e +-20 %, K_h +-10 %):
  the worst case of each design over every actuator of the box, not sampled: certified lower bounds of
  the modulus and delay margins, the stability margin, the peak of |Sup| and the plant that attains each.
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
uncertainty:
  samples: 1000
  seed: 7
  sampling: latin_hypercube
  parameters:
    mgh: {relative: 0.3}       # payload m.g.h, +-30 %
    beta_e: {relative: 0.2}    # oil bulk modulus (temperature, entrained air), +-20 %
    K_h: {relative: 0.1}       # hydraulic stiffness, +-10 %
  redesign: false
  worst_case: {tolerance: 0.01}   # certified to a 1 % gap

