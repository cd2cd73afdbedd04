name: solver_unknown_method
description: A solver method scipy does not have (was a ValueError from solve_ivp, exit 3)
probe: surface
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us, solver: {method: Euler}}
