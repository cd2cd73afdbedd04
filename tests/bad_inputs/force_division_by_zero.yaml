name: division_by_zero
description: A custom law that divides by zero
parameters:
  k: 7.5 N/m
elements:
  - {type: custom, between: [surface, ground], force: "1/0*e + k*e"}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
