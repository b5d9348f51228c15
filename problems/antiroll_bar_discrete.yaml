# An identified discrete-time plant: the paper's actuator (eq. 5) as an identification tool would
# give it at Te = 0.1 s, B(q^-1) and A(q^-1) in ascending powers of q^-1 (here the ZOH of eq. (5),
# printed to 6 significant digits as an ARX fit would be). studio reduces it in discrete time
# (l1 on the impulse-response sequence), chooses the order from an error budget, and designs the
# paper's RST on the discrete ROM, checked on the discrete HOM (no ZOH: the plant is discrete).
name: antiroll_bar_discrete
description: >
  The anti-roll-bar actuator identified at Te = 0.1 s (8th order), reduced in discrete time by
  the GA + IPOPT with the order chosen from a 5 % l1 budget, then RST pole placement.
plant:
  discrete:
    sampling_time: 0.1
    B: [0, 0.00327854, 0.064162, 0.147415, 0.1205, 0.06165, 0.0106109, 0.000169597, 3.39482e-07]
    A: [1, -2.08864, 2.07567, -1.43623, 0.635059, -0.546658, 0.365419, 0.00240339, 4.98040e-06]
    delay: 0
reduction:
  order: auto
  tolerance: {relative: 0.05}
  orders: [1, 2, 3, 4, 5, 6]
  criterion: l1
  ga:
    population: 150
    generations: 60
    elite: 10
    seed: 1
control:
  sampling_time: 0.1
  designs:
    studio:
      type: pole_placement
      model: rom
      closed_loop:
        plant_poles: true
        auxiliary: [0.5]
      integrator: true
      tracking:
        reference_model:
          poles: [0.8187, 0.5]
simulation:
  duration: 10
  reference: 1
  disturbance: {time: 5, size: 0.1}
