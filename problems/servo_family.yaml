# A family of identified models: a lightly damped servo (damping 0.2, a 0.1 s actuator lag) whose
# resonance moves from 6 to 12 rad/s with its load, identified at Ts = 0.05 s (constructed here
# from the continuous models and printed to 6 significant digits, as an ARX fit would give them).
# The nominal plant is the middle load; the light load is given in discrete time, the heavy load
# as its continuous model, discretised by studio. Every design is analysed on every model.
name: servo_family
description: >
  One RST controller for a servo whose resonance moves from 6 to 12 rad/s with its load: pole
  placement on the nominal model, and a synthesis from goals held on all three models.
plant:
  discrete:
    sampling_time: 0.05
    B: [0, 0.0141476, 0.0474722, 0.0100768]
    A: [1, -2.25958, 1.8379, -0.506617]
models:
  light:
    discrete:
      sampling_time: 0.05
      B: [0, 0.0245827, 0.0806259, 0.0169952]
      A: [1, -2.08258, 1.6819, -0.477114]
  heavy:
    zpk:
      poles: [[-1.2, 5.87878], -10.0]
      gain: 360.0
control:
  sampling_time: 0.05
  designs:
    placed:
      type: pole_placement
      model: hom
      closed_loop:
        continuous: [{natural_frequency: 3.0, damping: 0.9}]
        auxiliary: [0.4, 0.4]
    tuned:
      type: synthesis
      model: hom
      robust_over: all
      goals: {modulus_margin: 0.5, delay_margin: 0.05}
      objective: disturbance_rejection
      scenarios: 1
      search:
        natural_frequencies: [1.0, 1.5, 2.0, 3.0, 4.0]
        dampings: [0.8, 1.0]
        auxiliary: [0.3, 0.5]
simulation:
  duration: 10
  disturbance: {time: 5, size: 0.1}
