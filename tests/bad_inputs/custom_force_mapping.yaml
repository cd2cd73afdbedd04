name: force_mapping
description: A custom element whose force is a mapping
parameters:
  k: 7.5 N/m
elements:
  - {type: custom, between: [surface, ground], force: {a: 1}}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
