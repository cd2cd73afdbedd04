name: material_mixed
description: A material (springs give E) with one spring that gives a stiffness k
parameters: {E1: 10 kPa, E2: 20 kPa, eta: 200 Pa*s}
elements:
  - {type: spring, between: [surface, ground], E: E1}
  - {type: spring, between: [surface, n1], k: 3 N/m}
  - {type: dashpot, between: [n1, ground], eta: eta}
experiment: {type: relaxation, strain: 0.01, duration: 0.1 s}
