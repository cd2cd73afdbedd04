name: snls
description: Standard nonlinear solid, the SLS with its equilibrium spring replaced by a DMT (Hertz) contact
reference: "López-Guerra & Solares 2014, Figs. 4-5 and 10 (tapping at z_c = 80 nm)"
parameters:
  E_sample: 3 GPa
  E_tip: 150 GPa
  nu_sample: 0.3
  nu_tip: 0.3
  R: 10 nm
  k: 7.5 N/m
  c: 0.5e-5 N*s/m
elements:
  - {type: dmt,     between: [surface, ground], E_sample: E_sample, E_tip: E_tip, nu_sample: nu_sample, nu_tip: nu_tip, R: R}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
