name: between_mapping
description: An element that names a mapping as a node
parameters:
  k: 7.5 N/m
elements:
  - {type: spring, between: [{a: 1}, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
