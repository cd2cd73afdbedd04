name: fractional_maxwell_bad_band
description: Fractional Maxwell arm whose ladder band is upside down
parameters:
  k: 5 N/m
elements:
  - {type: spring,    between: [surface, n1], k: k}
  - {type: springpot, between: [n1, ground],  c_alpha: 2 N*s^0.3/m, alpha: 0.3, band: [1 MHz, 1 Hz]}
experiment: {type: relaxation, displacement: -5 nm, duration: 1 s}
