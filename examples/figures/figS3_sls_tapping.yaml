model: sls
description: >-
  Fig. S3 (Supporting Information): the SLS of Fig. 3b (k_e = k = 7.5 N/m, c = 5e-5 N s/m) under the
  tapping of figS3_wiechert_tapping.yaml, for the comparison of the two force-distance curves (the
  same scene as examples/sls_tapping.yaml). The tip's a0 = 0.2 nm is springnet's choice (the paper
  never gives a0); it sets the adhesion H R/(6 a0^2) felt in contact, the minimum of every force-
  distance curve.
reference: "López-Guerra & Solares 2014, Supporting Information, Fig. S3"
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
