name: latin1
description: A file saved as Latin-1, not UTF-8
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 50 µN*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
