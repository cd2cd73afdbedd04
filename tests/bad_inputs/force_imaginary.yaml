name: imaginary
description: A custom law with an imaginary constant
parameters:
  k: 7.5 N/m
elements:
  - {type: custom, between: [surface, ground], force: "sqrt(-1)*e + k*e"}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
