model: kelvin_voigt
description: >-
  Fig. 2c: tapping over the Kelvin-Voigt surface of Fig. 2b (z_c = 80 nm, f0 = 75 kHz, A01 = 100 nm,
  k = 4 N/m, Q = 220, 450, 750 as the Methods say). The force jumps by -c dz_tip/dt at impact; the
  inset is the surface, the tip and the force over one period. The tip's a0 = 0.2 nm is springnet's
  choice (the paper never gives a0); it sets the adhesion H R/(6 a0^2) felt in contact, the minimum
  of every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 2c"
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
