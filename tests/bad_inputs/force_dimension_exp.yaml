name: force_dimension_exp
description: A custom law with a length inside exp
parameters:
  k: 7.5 N/m
elements:
  - {type: spring, between: [surface, ground], k: k}
  - {type: custom, between: [surface, ground], force: "k*e*exp(e)"}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
