# Tapping over the SLS of Fig. 3b with the default cantilever (the reference scene of tests/reference/).
model: sls
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
