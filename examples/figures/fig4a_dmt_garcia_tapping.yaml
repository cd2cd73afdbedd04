model: dmt_garcia
description: >-
  Fig. 4a: tapping over the DMT-García sample (E_s = 3 GPa, E_t = 150 GPa, nu = 0.3, R = 10 nm, H =
  2e-19 J, eta = 400 Pa s); conservative, dissipative and total force against tip position (inset:
  against time). Cantilever as the caption: f0 = 50 kHz, A01 = 50 nm, k = 10 N/m. The caption's z_c
  = 80 nm is inconsistent with A01 = 50 nm (the tip would never come closer than 30 nm to the
  surface, and the curves show contact): z_c = 40 nm (0.8 A01, the ratio of the other tapping
  figures, 80 nm / 100 nm) is chosen. The tip's a0 = 0.2 nm is springnet's choice (the paper never
  gives a0); it sets the adhesion H R/(6 a0^2) felt in contact, the minimum of every force-distance
  curve.
reference: "López-Guerra & Solares 2014, Fig. 4a"
experiment:
  type: tapping
  z_c: 40 nm
  cantilever: {k: 10 N/m, f0: 50 kHz, Q: [220, 450, 750], free_amplitude: 50 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
