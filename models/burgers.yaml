name: burgers
description: Burgers model, a Maxwell arm (k1, c1) in series with a Kelvin-Voigt unit (k2, c2)
reference: "classic four-parameter model (not in the paper); creep x = F/k1 + F t/c1 + F/k2 (1 - exp(-k2 t/c2))"
parameters:
  k1: 7.5 N/m
  c1: 1e-4 N*s/m
  k2: 5 N/m
  c2: 1e-5 N*s/m
elements:
  - {type: spring,  between: [surface, n1], k: k1}
  - {type: dashpot, between: [n1, n2],      c: c1}
  - {type: spring,  between: [n2, ground],  k: k2}
  - {type: dashpot, between: [n2, ground],  c: c2}
experiment: {type: creep, force: -35 nN, t_step: 0 s, duration: 50 us}
