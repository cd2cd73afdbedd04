name: force_dimension
description: A custom law that adds a stiffness to a force
parameters:
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: custom, between: [surface, ground], force: "k + c*v"}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
