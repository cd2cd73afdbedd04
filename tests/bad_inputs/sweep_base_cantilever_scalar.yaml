# Scene: a sweep whose base cantilever: is a number, not a mapping
model: sls
experiment:
  type: sweep
  base:
    type: tapping
    z_c: 80 nm
    cantilever: 12
  vary: {f0: [50 kHz, 75 kHz]}
