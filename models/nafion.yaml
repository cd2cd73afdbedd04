name: nafion
description: >-
  Linearised Nafion model (Boyce): a standard linear fluid (lone dashpot c1 in parallel with the
  Maxwell arm k2-c2) in series with spring k1, in parallel with the equilibrium spring k_e
reference: "López-Guerra & Solares 2014, Fig. 3e,f (topology read from the text, docs/physics.md §9)"
parameters:
  k_e: 20 N/m
  k1: 10 N/m
  k2: 5 N/m
  c1: 1e-5 N*s/m
  c2: 1e-4 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, A],      k: k1}
  - {type: dashpot, between: [A, ground],       c: c1}
  - {type: spring,  between: [A, B],            k: k2}
  - {type: dashpot, between: [B, ground],       c: c2}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
