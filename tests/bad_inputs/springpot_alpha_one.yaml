name: fractional_maxwell_alpha_one
description: Fractional Maxwell arm whose springpot has order 1 (a dashpot)
parameters:
  k: 5 N/m
  c_alpha: 2 N*s/m
elements:
  - {type: spring,    between: [surface, n1], k: k}
  - {type: springpot, between: [n1, ground],  c_alpha: c_alpha, alpha: 1}
experiment: {type: relaxation, displacement: -5 nm, duration: 1 s}
