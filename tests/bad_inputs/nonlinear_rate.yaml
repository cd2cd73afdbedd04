name: quadratic_drag
description: A custom element with a force quadratic in the rate, beside a spring
parameters:
  c: 5.0e-5
  k: 7.5 N/m
elements:
  - {type: custom, between: [surface, ground], force: "c*v**2"}
  - {type: spring, between: [surface, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
