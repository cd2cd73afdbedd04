model: snls
description: >-
  Fig. 5b: tapping over the standard nonlinear solid (the DMT values of Fig. 4 as the equilibrium
  contact, k = 7.5 N/m, c = 0.5e-5 N s/m). The caption's 'cantilever as in Figure 2b' means Fig. 2c
  (2b is a creep test): z_c = 80 nm, f0 = 75 kHz, A01 = 100 nm, k = 4 N/m. Inset: surface and
  dashpot over one period. The tip's a0 = 0.2 nm is springnet's choice (the paper never gives a0);
  it sets the adhesion H R/(6 a0^2) felt in contact, the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 5b"
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
