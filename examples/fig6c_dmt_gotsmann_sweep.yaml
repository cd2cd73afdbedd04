# Paper Fig. 6c: DMT-Gotsmann static sample.
model: dmt_gotsmann
experiment:
  type: sweep
  base:
    type: tapping
    z_c: 80 nm
    cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
    tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
  vary:
    f0: [25 kHz, 75 kHz, 125 kHz, 175 kHz]
    setpoint: [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
