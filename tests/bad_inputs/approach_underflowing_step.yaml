# Scene: an approach whose step is below double precision in SI (1e-309 m)
model: sls
experiment:
  type: approach
  z_c: {from: 120 nm, to: 10 nm, step: 1e-300 nm}
