model: nafion
description: >-
  Fig. 8b: dissipation of the Nafion model with c1 = 0.5e-5 and a stiff c2 = 100e-5 N s/m (k_e = 20,
  k1 = 10, k2 = 5 N/m) against setpoint A1/A01, one curve per frequency; the inset is its slope near
  the maxima. The caption gives no grid: setpoints 0.1 to 0.9, in steps of 0.05 from 0.4 to 0.6
  where the maxima lie (for the slope inset), of 0.1 outside at the four frequencies of the force-
  distance panel. The tip's a0 = 0.2 nm is springnet's choice (the paper never gives a0); it sets
  the adhesion H R/(6 a0^2) felt in contact, the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 8b"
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
    setpoint: [0.1, 0.2, 0.3, 0.4, 0.45, 0.5, 0.55, 0.6, 0.7, 0.8, 0.9]
