# Scene overriding a parameter of a preset with a mapping
model: sls
parameters:
  k: {a: 1}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
