name: static_law_zero_modulus
description: A static sample law with a zero tip modulus (was a ZeroDivisionError, exit 3)
tip_force: dmt_gotsmann
parameters:
  E_sample: 3 GPa
  E_tip: 0 GPa
  nu_sample: 0.3
  nu_tip: 0.3
  R: 10 nm
  gamma0: 3e-7 kg/s
  z0: 0.75 nm
experiment: {type: tapping, z_c: 80 nm}
