model: snls
description: >-
  Fig. 10c: surface and dashpot positions of the standard nonlinear solid of Fig. 5 over one period
  (time in periods) at two frequencies, 25 and 175 kHz (the caption says only 'two cases'), at z_c =
  80 nm (cantilever of Fig. 6: A01 = 100 nm, k = 4 N/m). The tip's a0 = 0.2 nm is springnet's choice
  (the paper never gives a0); it sets the adhesion H R/(6 a0^2) felt in contact, the minimum of
  every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 10c"
experiment:
  type: sweep
  base:
    type: tapping
    z_c: 80 nm
    cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
    tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
  vary:
    f0: [25 kHz, 175 kHz]
