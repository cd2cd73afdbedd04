name: exp_overflow
description: A custom law whose constant overflows
parameters:
  c: 5e-5 N*s/m
  k: 7.5 N/m
elements:
  - {type: custom, between: [surface, ground], force: "exp(1e10)*e + c*v"}
  - {type: spring, between: [surface, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
