# Scene: a sweep over an empty list (a grid of no points)
model: sls
experiment:
  type: sweep
  base: {z_c: 80 nm}
  vary:
    z_c: []
