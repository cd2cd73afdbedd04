name: type_mapping
description: An element whose type is a mapping
parameters:
  k: 7.5 N/m
elements:
  - {type: {x: 1}, between: [surface, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
