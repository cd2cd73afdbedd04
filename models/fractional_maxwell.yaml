name: fractional_maxwell
description: Fractional Maxwell model, a spring in series with a springpot (relaxes as k E_alpha(-(t/tau)^alpha), tau^alpha = c_alpha/k)
reference: "Scott-Blair's springpot; the fractional Maxwell model as in Mainardi 2010, Fractional Calculus and Waves in Linear Viscoelasticity, ch. 3 (example values: tau = 10 us)"
parameters:
  k: 7.5 N/m
  c_alpha: 0.237 N*s^0.3/m
  alpha: 0.3
elements:
  - {type: spring,    between: [surface, n1], k: k}
  - {type: springpot, between: [n1, ground],  c_alpha: c_alpha, alpha: alpha}
experiment: {type: relaxation, displacement: -5 nm, t_step: 0 s, duration: 1 ms, spacing: log}
