# An identified model with its own uncertainty: an ARX(4, 4, 1) fit of a lightly damped servo
# (a resonance at 3 rad/s, damping 0.1) at Ts = 0.3 s, from 2000 samples of simulated data
# (problems/models/make_identified_servo.py). Each coefficient comes with its standard deviation,
# as identification tools report them; the box holds every coefficient within 2 of them. Every
# design's worst case over the box is certified, and the synthesis is certified over it.
name: identified_servo
description: >
  One RST controller for an identified servo that holds on every model its identification allows:
  each coefficient of A and B within two standard deviations of its estimate.
plant:
  discrete:
    sampling_time: 0.3
    A: [1.0, -1.74221, 1.54808, -0.532444, 0.0231762]
    B: [0.0, 0.0303806, 0.175493, 0.0876052, 0.00315127]
control:
  sampling_time: 0.3
  designs:
    placed:
      type: pole_placement
      model: hom
      integrator: true
      closed_loop:
        continuous: [{natural_frequency: 1.0, damping: 0.9}]
        auxiliary: [0.3, 0.3, 0.3]
    tuned:
      type: synthesis
      model: hom
      integrator: true
      goals: {modulus_margin: 0.4, delay_margin: 0.3}
      objective: disturbance_rejection
      robust_over: [uncertainty]
      scenarios: 100
      validation_samples: 1000
      search:
        natural_frequencies: [0.5, 0.75, 1.0, 1.5]
        dampings: [0.8, 1.0]
        auxiliary: [0.3, 0.5]
        fir_lengths: [2, 4]
simulation:
  duration: 30
  disturbance: {time: 15, size: 0.1}
uncertainty:
  samples: 1000
  seed: 3
  coefficients:
    A: [0.0, 0.00597, 0.0103, 0.00896, 0.00289]
    B: [0.0, 2.24e-05, 0.000183, 0.00105, 0.00054]
  scale: 2
  worst_case: true
