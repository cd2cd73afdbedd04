name: maxwell
description: Linear Maxwell model, a spring in series with a dashpot (relaxes to zero, never recovers)
reference: "López-Guerra & Solares 2014, Fig. 1 (a, b: stress relaxation; c: prescribed taps)"
parameters:
  k: 7.5 N/m
  c: 1e-4 N*s/m
elements:
  - {type: spring,  between: [surface, n1],    k: k}
  - {type: dashpot, between: [n1, ground],     c: c}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
