name: kelvin_voigt
description: Linear Kelvin-Voigt model, a spring in parallel with a dashpot (creeps, cannot relax)
reference: "López-Guerra & Solares 2014, Fig. 2 (b: creep under -35 nN; c: tapping)"
parameters:
  k: 7.5 N/m
  c: 1e-6 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: k}
  - {type: dashpot, between: [surface, ground], c: c}
experiment: {type: creep, force: -35 nN, t_step: 0 s, duration: 5 us}
