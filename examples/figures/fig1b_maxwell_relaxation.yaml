model: maxwell
description: >-
  Fig. 1b: stress relaxation of a Linear Maxwell surface held 5 nm down from t = 20 us (k = 7.5 N/m,
  c = 1e-4 N s/m; the caption's unit 'N m' for c is a misprint, N s/m is meant). The force drops to
  zero with the single relaxation time c/k = 13.3 us.
reference: "López-Guerra & Solares 2014, Fig. 1b"
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us, points: 2001}
