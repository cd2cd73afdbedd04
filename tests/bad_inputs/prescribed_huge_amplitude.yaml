name: prescribed_huge_amplitude
description: A prescribed amplitude whose square overflows a double (was exit 3)
probe: surface
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: prescribed, z_c: 80 nm, amplitude: 1e200 m, frequency: 25 kHz, cycles: 1}
