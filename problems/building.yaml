# SLICOT benchmark: the Los Angeles University Hospital building (n = 48), given as its state
# space from the collection's MATLAB file (problems/models/README.md), reduced to order 10 by
# H-infinity. The file's own Hankel singular values are the reference for studio's.
name: building
description: >
  Los Angeles University Hospital building, 48 states (SLICOT benchmark build.mat), reduced to
  order 10 by H-infinity model reduction: GA, then IPOPT, against balanced truncation.
plant:
  state_space:
    file: models/build.mat
reduction:
  order: 10
  criterion: hinf
  ga:
    population: 60
    generations: 100
    elite: 4
    stall_generations: 100
    seed: 1
