model: kelvin_voigt
description: >-
  Fig. S1 (Supporting Information, not reproduced in the paper's text): the Kelvin-Voigt surface of
  Fig. 2c under the same tapping, for three dashpot constants. The text says only 'higher values of
  c_d'; c = 1e-6 (the paper's), 1e-5 and 3e-5 N s/m are chosen. With a stiff dashpot the surface
  leaves the tip at once after the turning point (it creeps from the beginning of the retraction);
  with the paper's c it follows the tip up until contact is lost. The tip's a0 = 0.2 nm is
  springnet's choice (the paper never gives a0); it sets the adhesion H R/(6 a0^2) felt in contact,
  the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Supporting Information, Fig. S1"
experiment:
  type: sweep
  base:
    type: tapping
    z_c: 80 nm
    cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
    tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
  vary:
    c: [1e-6 N*s/m, 1e-5 N*s/m, 3e-5 N*s/m]
