name: sls
description: Standard linear solid, an equilibrium spring in parallel with a Maxwell arm
reference: "López-Guerra & Solares 2014, Fig. 3a,b (relaxation 75 nN -> 37.5 nN)"
parameters:
  k_e: 7.5 N/m
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k_e}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
