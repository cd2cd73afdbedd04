# Scene: a ramp that starts at the surface (in contact)
model: sls
experiment:
  type: ramp
  from: 0 nm
  to: -5 nm
