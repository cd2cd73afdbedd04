name: fractional_kelvin_voigt
description: Fractional Kelvin-Voigt model, a spring beside a springpot (creeps as (F0/k)(1 - E_alpha(-(t/tau)^alpha)), tau^alpha = c_alpha/k)
reference: "Scott-Blair's springpot; the fractional Kelvin-Voigt model as in Mainardi 2010, Fractional Calculus and Waves in Linear Viscoelasticity, ch. 3 (example values: tau = 10 us)"
parameters:
  k: 7.5 N/m
  c_alpha: 0.237 N*s^0.3/m
  alpha: 0.3
elements:
  - {type: spring,    between: [surface, ground], k: k}
  - {type: springpot, between: [surface, ground], c_alpha: c_alpha, alpha: alpha}
experiment: {type: creep, force: -35 nN, t_step: 0 s, duration: 1 ms, spacing: log}
