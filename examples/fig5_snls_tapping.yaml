# Paper Fig. 5: tapping over the standard nonlinear solid (DMT equilibrium contact + Maxwell arm).
model: snls
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
