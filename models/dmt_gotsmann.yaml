name: dmt_gotsmann
description: Static sample, DMT contact with Gotsmann's distance-dependent damping -gamma0 exp(-(g+a0)/z0) dz/dt
reference: "López-Guerra & Solares 2014, Fig. 4b and Fig. 6c"
tip_force: dmt_gotsmann
parameters:
  E_sample: 3 GPa
  E_tip: 150 GPa
  nu_sample: 0.3
  nu_tip: 0.3
  R: 10 nm
  gamma0: 3e-7 kg/s
  z0: 0.75 nm
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
