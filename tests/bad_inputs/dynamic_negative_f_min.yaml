name: negative_f_min
description: A spectrum from a negative frequency
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: dynamic, f_min: -1 Hz, f_max: 100 MHz, points: 200}
