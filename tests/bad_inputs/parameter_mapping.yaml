name: parameter_mapping
description: A parameter whose value is a mapping
parameters:
  k: {a: 1}
elements:
  - {type: spring, between: [surface, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
