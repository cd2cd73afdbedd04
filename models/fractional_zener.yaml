name: fractional_zener
description: Fractional Zener (standard linear solid) model, an equilibrium spring beside a fractional Maxwell arm
reference: "Bagley & Torvik 1983/1986 (fractional standard solid); Mainardi 2010, ch. 3 (example values: k_e = k = 7.5 N/m, tau = 10 us)"
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c_alpha: 0.237 N*s^0.3/m
  alpha: 0.3
elements:
  - {type: spring,    between: [surface, ground], k: k_e}
  - {type: spring,    between: [surface, n1],     k: k}
  - {type: springpot, between: [n1, ground],      c_alpha: c_alpha, alpha: alpha}
experiment: {type: dynamic, f_min: 1 Hz, f_max: 100 MHz, points: 200}
