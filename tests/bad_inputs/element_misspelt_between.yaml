name: misspelt_between
description: A spring whose between is spelt betwen
parameters: {k: 7.5 N/m, c: 5e-5 N*s/m}
elements:
  - {type: spring, between: [surface, ground], k: k}
  - {type: spring, betwen: [surface, n1], k: k}
  - {type: dashpot, between: [n1, ground], c: c}
