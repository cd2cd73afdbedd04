name: generalized_maxwell
description: Generalised Maxwell (Prony series) with three arms spanning three decades of relaxation time
reference: "example (not in the paper): tau_i = c_i/k_i = 0.1, 1, 10 us"
parameters:
  k_e: 10 N/m
  k1: 5 N/m
  c1: 5e-7 N*s/m
  k2: 5 N/m
  c2: 5e-6 N*s/m
  k3: 5 N/m
  c3: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k1}
  - {type: dashpot, between: [n1, ground],      c: c1}
  - {type: spring,  between: [surface, n2],     k: k2}
  - {type: dashpot, between: [n2, ground],      c: c2}
  - {type: spring,  between: [surface, n3],     k: k3}
  - {type: dashpot, between: [n3, ground],      c: c3}
experiment: {type: dynamic, f_min: 100 Hz, f_max: 100 MHz, points: 200}
