name: zero_duration
description: A creep run of no duration
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: creep, force: -35 nN, t_step: 0 s, duration: 0 s}
