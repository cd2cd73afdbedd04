model: dmt_gotsmann
description: >-
  Fig. 6c: force-distance curves of the DMT-Gotsmann sample of Fig. 4b at four cantilever
  frequencies, z_c = 80 nm, A01 = 100 nm, k = 4 N/m. The caption names no frequencies; those of the
  text of Fig. 8 (25 to 175 kHz) are used for every dissipation figure. The tip's a0 = 0.2 nm is
  springnet's choice (the paper never gives a0); it sets the adhesion H R/(6 a0^2) felt in contact,
  the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 6c"
experiment:
  type: sweep
  base:
    type: tapping
    z_c: 80 nm
    cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
    tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
  vary:
    f0: [25 kHz, 75 kHz, 125 kHz, 175 kHz]
