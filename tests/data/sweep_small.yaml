name: sweep_small
description: A third-order plant with a pole-placement design on the HOM, for the sweep tests.
plant:
  transfer_function:
    num: [10.0]
    den: [1.0, 8.0, 17.0, 10.0]
control:
  sampling_time: 0.1
  designs:
    pp:
      type: pole_placement
      model: hom
      closed_loop:
        continuous: [{natural_frequency: 2.0, damping: 0.8}]
        auxiliary: [0.3, 0.3]
simulation:
  duration: 6.0
  disturbance: {time: 3.0, size: 0.1}
report:
  formats: []
uncertainty:
  samples: 24
  seed: 3
  parameters:
    gain: {relative: 0.3}
    time_scale: {uniform: [0.8, 1.25]}
    den[3]: {normal: {mean: 10.0, std: 1.0}}
