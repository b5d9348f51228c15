# The paper's actuator (seed/000, eq. 5) with the robust (Youla) design of antiroll_bar.yaml,
# whose R and S have degree 8, reduced to controllers an implementer can take (issue 26):
# degree 3 by output matching (Syp kept), and the least degree that keeps the margins and Syp
# within 5 % (auto).
name: antiroll_bar_reduced
description: >
  The robust RST design of the anti-roll-bar actuator (degree 8) reduced to degree 3 and to the
  least degree that keeps ΔM ≥ 0.5 and Δτ ≥ 0.1 s on the ROM and the HOM, by the GA then IPOPT
  on the closed-loop output sensitivity, beside truncation and (weighted) balanced truncation.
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
    stall_generations: 1500
    seed: 1
control:
  sampling_time: 0.1
  designs:
    studio:                # the paper's specification on studio's ROM (unstable on the HOM)
      type: pole_placement
      closed_loop:
        plant_poles: true
        auxiliary: [0.5]
      tracking:
        reference_model:
          poles: [0.8187, 0.5]
    robust:                # its Youla-Kucera refinement (cvxpy): degree 8, stable on the HOM
      type: robust
      central: studio
      fir_length: 6
      modulus_margin: 0.5
      delay_margin: 0.1
      tracking:
        reference_model:
          poles: [0.8187, 0.5]
        notch_frequencies: [11.08]
    robust_3:              # degree 3: R and S with 4 coefficients each, the integrator kept
      type: reduced
      from: robust
      order: 3
      criterion: output_matching
      keep:
        modulus_margin: 0.5
        delay_margin: 0.1
      robust_over: [rom, hom]
    robust_auto:           # the least degree that keeps the margins on the ROM and the HOM,
      type: reduced        # with its Syp within 5 % (relative H2) of the full loop's
      from: robust
      order: auto
      criterion: output_matching
      criterion_budget: 0.05
      keep:
        modulus_margin: 0.5
        delay_margin: 0.1
      robust_over: [rom, hom]
simulation:
  duration: 10.0
  reference: 1.0
  disturbance:
    time: 5.0
    size: 0.1
