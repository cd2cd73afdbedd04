name: huge_q
description: A tapping run with a quality factor of 1e308
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [1e308, 1, 1], free_amplitude: 100 nm}
