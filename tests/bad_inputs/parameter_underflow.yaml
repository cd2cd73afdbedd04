name: underflow
description: A stiffness that underflows double precision (read as 0, the stiffness matrix singular)
parameters: {k_e: 7.5 N/m, k: '1e-400 N/m', c: 5e-5 N*s/m}
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
