# 1/(s+1)^12 given by its poles: the expanded polynomial has already lost them (np.roots splits a
# 12-fold root by about eps^(1/12) ~ 5%), so this plant is the test of the block realisation
# (one dense cluster, responses by matrix exponentials). Hankel singular values start
# 0.8306, 0.4817, 0.2019 (50-digit Lyapunov reference in tests/test_corpus.py).
name: repeated_poles12
description: 1/(s+1)^12 reduced to 3rd order by H2.
plant:
  zpk:
    poles: [-1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0]
    gain: 1.0
reduction:
  order: 3
  criterion: h2
  ga: {population: 100, generations: 300, seed: 1}
