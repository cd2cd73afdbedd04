model: nafion
description: >-
  Fig. 7a inset: dissipation of the Nafion model with c1 = c2 = 1e-5 N s/m (k_e = 20, k1 = 10, k2 =
  5 N/m) against frequency, one curve per setpoint. The text gives the range 10-200 kHz; the caption
  no grid: 10, 25, 50, ..., 200 kHz at setpoints 0.2, 0.4, 0.6, 0.8. The tip's a0 = 0.2 nm is
  springnet's choice (the paper never gives a0); it sets the adhesion H R/(6 a0^2) felt in contact,
  the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 7a inset"
parameters: {k_e: 20 N/m, k1: 10 N/m, k2: 5 N/m, c1: 1e-5 N*s/m, c2: 1e-5 N*s/m}
experiment:
  type: sweep
  base:
    type: tapping
    z_c: 80 nm
    cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
    tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
  vary:
    f0: [10 kHz, 25 kHz, 50 kHz, 75 kHz, 100 kHz, 125 kHz, 150 kHz, 175 kHz, 200 kHz]
    setpoint: [0.2, 0.4, 0.6, 0.8]
