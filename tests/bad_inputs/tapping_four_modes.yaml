# Scene: four quality factors (springnet simulates 1 to 3 modes)
model: sls
experiment:
  type: tapping
  z_c: 80 nm
  cantilever:
    Q: [220, 450, 750, 900]
