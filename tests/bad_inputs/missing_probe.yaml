name: kelvin_voigt_top
description: A Kelvin-Voigt solid on a node called top; no probe key, so the probe is surface
parameters:
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [top, ground], k: k}
  - {type: dashpot, between: [top, ground], c: c}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
