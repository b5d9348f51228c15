# SLICOT benchmark: the clamped beam (n = 348), given as its state space from the collection's
# MATLAB file (problems/models/README.md), reduced to order 10 by H-infinity.
name: beam
description: >
  Clamped beam, 348 states (SLICOT benchmark beam.mat), reduced to order 10 by H-infinity
  model reduction: GA, then IPOPT, against balanced truncation.
plant:
  state_space:
    file: models/beam.mat
reduction:
  order: 10
  criterion: hinf
  ga:
    population: 60
    generations: 100
    elite: 4
    stall_generations: 100
    seed: 1
