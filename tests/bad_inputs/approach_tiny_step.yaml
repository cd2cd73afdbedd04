# Scene: an approach whose step makes a grid of ~1e202 points
model: sls
experiment:
  type: approach
  retract: false
  z_c: {from: 120 nm, to: 10 nm, step: 1e-200 nm}
