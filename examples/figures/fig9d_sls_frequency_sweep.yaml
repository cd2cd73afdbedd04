model: sls
description: >-
  Fig. 9d: dissipation of the SLS that approximates the Wiechert model of Fig. 9a (k_e = 17.5, k =
  7.5 N/m, c = 0.5e-5 N s/m) against frequency, one curve per setpoint. The text gives the range
  10-200 kHz; the caption no grid: 10, 25, 50, ..., 200 kHz at setpoints 0.2, 0.4, 0.6, 0.8. The
  tip's a0 = 0.2 nm is springnet's choice (the paper never gives a0); it sets the adhesion H R/(6
  a0^2) felt in contact, the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 9d"
parameters: {k_e: 17.5 N/m, k: 7.5 N/m, c: 0.5e-5 N*s/m}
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
