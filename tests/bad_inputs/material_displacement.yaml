name: material_displacement
description: A relaxation of a material given a displacement instead of a strain
parameters: {E1: 10 kPa, E2: 20 kPa, eta: 200 Pa*s}
elements:
  - {type: spring, between: [surface, ground], E: E1}
  - {type: spring, between: [surface, n1], E: E2}
  - {type: dashpot, between: [n1, ground], eta: eta}
experiment: {type: relaxation, displacement: -5 nm, duration: 0.1 s}
