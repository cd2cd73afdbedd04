name: tip_nan
description: A tapping run with a tip radius that is not a number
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
  tip: {R: .nan, hamaker: 2e-19 J, a0: 0.2 nm}
