# A soft hydrogel (a standard linear solid material: moduli, not stiffnesses) indented by a 5 um sphere on a
# soft cantilever: approach 2 um into it at 10 um/s, dwell 0.1 s, retract (docs/physics.md §14).
name: hydrogel_sls
description: Standard linear solid material (E_inf 10 kPa, arm 20 kPa with 10 ms), indented by a 5 um sphere
parameters:
  E_inf: 10 kPa        # the relaxed modulus
  E_arm: 20 kPa        # the Maxwell arm's modulus (E(0) = 30 kPa)
  eta: 200 Pa*s        # the arm's viscosity: tau = eta/E_arm = 10 ms
elements:
  - {type: spring,  between: [surface, ground], E: E_inf}
  - {type: spring,  between: [surface, n1],     E: E_arm}
  - {type: dashpot, between: [n1, ground],      eta: eta}
experiment:
  type: ramp
  from: 1 um
  to: -2 um
  velocity: 10 um/s
  dwell: 0.1 s
  cantilever: {k: 0.5 N/m}
  indenter: {shape: sphere, R: 5 um, nu: 0.5}
  points: 1001
