# Scene: a preset with an override the preset's element refuses
model: sls
parameters:
  c: -1e-5 N*s/m
