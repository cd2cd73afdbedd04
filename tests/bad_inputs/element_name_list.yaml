name: name_list
description: An element whose name is a list
parameters:
  k: 7.5 N/m
elements:
  - {type: spring, name: [1], between: [surface, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
