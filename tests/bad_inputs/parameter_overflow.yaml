name: parameter_overflow
description: A spring stiffness beyond double precision
parameters:
  k: 1e400 N/m
elements:
  - {type: spring, between: [surface, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
