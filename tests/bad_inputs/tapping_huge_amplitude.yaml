name: tapping_huge_amplitude
description: A free amplitude whose square overflows a double (was an OverflowError, exit 3)
probe: surface
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: tapping, z_c: 80 nm, cantilever: {Q: [30], free_amplitude: 1e+302 nm}}
