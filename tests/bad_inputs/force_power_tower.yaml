name: power_tower
description: A custom law with a power tower of numbers
parameters:
  k: 7.5 N/m
elements:
  - {type: custom, between: [surface, ground], force: "((((9**64)**64)**64)**64)**64*e + k*e"}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
