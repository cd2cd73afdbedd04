name: wiechert
description: Wiechert model, an equilibrium spring in parallel with two Maxwell arms (two relaxation times)
reference: "López-Guerra & Solares 2014, Fig. 3c,d"
parameters:
  k_e: 20 N/m
  k1: 10 N/m
  k2: 5 N/m
  c1: 1e-5 N*s/m
  c2: 1e-4 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k1}
  - {type: dashpot, between: [n1, ground],      c: c1}
  - {type: spring,  between: [surface, n2],     k: k2}
  - {type: dashpot, between: [n2, ground],      c: c2}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
