name: fractional_maxwell_wrong_unit
description: Fractional Maxwell arm whose springpot coefficient is written as a damping coefficient
parameters:
  k: 5 N/m
elements:
  - {type: spring,    between: [surface, n1], k: k}
  - {type: springpot, between: [n1, ground],  c_alpha: 2 N*s/m, alpha: 0.3}
experiment: {type: relaxation, displacement: -5 nm, duration: 1 s}
