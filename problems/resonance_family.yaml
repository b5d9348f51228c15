# A family of identified models: a lightly damped 4th-order plant (damping 0.05 on its first
# resonance, 0.15 on a second at 30 rad/s) whose first resonance moves from 12 to 6 rad/s with its
# load, identified at Ts = 0.05 s with two samples of delay (constructed here from continuous models
# and printed to 6 significant digits, as an identification would give them). One controller must
# hold a modulus margin of 0.5 and a delay margin of 0.04 s on all three loops: the small-gain
# envelope around the nominal model finds none (search.conditions: envelope), each model's own loop
# does.
name: resonance_family
description: >
  One RST controller for a plant whose first resonance moves from 12 to 6 rad/s with its load: a
  synthesis from goals held on each of three identified models' own closed loops.
plant:
  discrete:
    sampling_time: 0.05
    A: [1.0, -1.90129, 1.84019, -1.25689, 0.609571]
    B: [0.0, 0.0, 0.0159255, 0.139055, 0.124826, 0.0117737]
models:
  light:
    discrete:
      sampling_time: 0.05
      A: [1.0, -1.7427, 1.80375, -1.15377, 0.600496]
      B: [0.0, 0.0, 0.0280692, 0.242226, 0.216916, 0.0205722]
  heavy:
    discrete:
      sampling_time: 0.05
      A: [1.0, -2.02243, 1.87159, -1.33615, 0.618783]
      B: [0.0, 0.0, 0.00712802, 0.0628181, 0.056531, 0.00531592]
control:
  sampling_time: 0.05
  designs:
    tuned:
      type: synthesis
      model: hom
      robust_over: all
      goals: {modulus_margin: 0.5, delay_margin: 0.04}
      objective: disturbance_rejection
      scenarios: 1
simulation:
  duration: 10
  disturbance: {time: 5, size: 0.1}
