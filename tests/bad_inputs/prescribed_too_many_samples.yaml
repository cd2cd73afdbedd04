name: prescribed_too_many_samples
description: A billion samples per period (memory beyond any machine)
probe: surface
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: prescribed, z_c: 80 nm, amplitude: 100 nm, frequency: 25 kHz, samples_per_period: 1000000000}
