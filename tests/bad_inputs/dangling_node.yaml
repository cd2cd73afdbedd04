name: sls_grund
description: Standard linear solid whose dashpot ends at a misspelt ground
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, grund],       c: c}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
