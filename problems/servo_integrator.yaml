# A position servo with an integrator and a transport delay: 1/(s (s+1) (0.1 s+1)^2), 0.05 s delay.
# Constructed (not from a paper) to exercise the stable/unstable decomposition (the integrator is
# kept exactly in every ROM) and the exact ZOH of a fractional delay.
name: servo_integrator
description: Integrating servo with a 0.05 s input delay, reduced to 3rd order by L1, RST at Ts = 0.1 s.
plant:
  zpk:
    poles: [0.0, -1.0, -10.0, -10.0]
    gain: 100.0
  delay: 0.05
reduction:
  order: 3
  criterion: l1
  ga: {population: 100, generations: 300, seed: 1}
control:
  sampling_time: 0.1
  designs:
    # auxiliary poles at z = 0 (the default): a fast loop on the ROM that the HOM does not survive
    minimal:
      type: pole_placement
      model: rom
      closed_loop:
        continuous: [{natural_frequency: 1.0, damping: 0.9}]
    # the same dominant pair, auxiliary poles at z = 0.6: modulus margin about 0.6 on ROM and HOM
    robustified:
      type: pole_placement
      model: rom
      closed_loop:
        continuous: [{natural_frequency: 1.0, damping: 0.9}]
        auxiliary: [0.6, 0.6, 0.6]
simulation:
  duration: 12.0
  disturbance: {time: 6.0, size: 0.1}
