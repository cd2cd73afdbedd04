# The rate dependence of the hydrogel's indentation (the material of hydrogel_indentation.yaml): the same ramp
# at four base velocities. Slow ramps see the relaxed modulus (E_Hertz near 10 kPa), fast ones the
# instantaneous one (near 30 kPa); the loop's area peaks in between (docs/physics.md §14).
name: hydrogel_sls
description: Standard linear solid material (E_inf 10 kPa, arm 20 kPa with 10 ms), indented at four velocities
parameters:
  E_inf: 10 kPa
  E_arm: 20 kPa
  eta: 200 Pa*s
elements:
  - {type: spring,  between: [surface, ground], E: E_inf}
  - {type: spring,  between: [surface, n1],     E: E_arm}
  - {type: dashpot, between: [n1, ground],      eta: eta}
experiment:
  type: sweep
  base:
    type: ramp
    from: 1 um
    to: -2 um
    cantilever: {k: 0.5 N/m}
    indenter: {shape: sphere, R: 5 um, nu: 0.5}
    points: 401
  vary:
    velocity: [1 um/s, 10 um/s, 100 um/s, 1 mm/s]
