model: wiechert
description: >-
  Fig. S3 (Supporting Information): tapping over the Wiechert model of Fig. 3d, compared with the
  SLS of Fig. 3b (examples/sls_tapping.yaml). The text gives no cantilever; that of Fig. 2c is used
  (z_c = 80 nm, f0 = 75 kHz, A01 = 100 nm, k = 4 N/m). Both curves: two minima, a loop, no force
  jump. The tip's a0 = 0.2 nm is springnet's choice (the paper never gives a0); it sets the adhesion
  H R/(6 a0^2) felt in contact, the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Supporting Information, Fig. S3"
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
