name: dmt_garcia
description: Static sample, DMT contact with García's viscous term -eta sqrt(R delta) dz/dt
reference: "López-Guerra & Solares 2014, Fig. 4a and Fig. 6b"
tip_force: dmt_garcia
parameters:
  E_sample: 3 GPa
  E_tip: 150 GPa
  nu_sample: 0.3
  nu_tip: 0.3
  R: 10 nm
  eta: 400 Pa*s
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
