name: floating_maxwell
description: A spring and a dashpot in series with nothing tied to ground
parameters:
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, n1], k: k}
  - {type: dashpot, between: [n1, n2],      c: c}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
