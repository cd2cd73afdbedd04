model: nafion
description: >-
  Fig. 8a: force-distance curves of the Nafion model with c1 = 0.5e-5 and a stiff c2 = 100e-5 N s/m
  (k_e = 20, k1 = 10, k2 = 5 N/m) at 25, 75, 125 and 175 kHz at z_c = 80 nm (cantilever of Fig. 6:
  A01 = 100 nm, k = 4 N/m). The tip's a0 = 0.2 nm is springnet's choice (the paper never gives a0);
  it sets the adhesion H R/(6 a0^2) felt in contact, the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 8a"
parameters: {k_e: 20 N/m, k1: 10 N/m, k2: 5 N/m, c1: 0.5e-5 N*s/m, c2: 100e-5 N*s/m}
experiment:
  type: sweep
  base:
    type: tapping
    z_c: 80 nm
    cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
    tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
  vary:
    f0: [25 kHz, 75 kHz, 125 kHz, 175 kHz]
