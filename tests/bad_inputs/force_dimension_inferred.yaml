name: force_dimension_inferred
description: A bare-number parameter used as a stiffness and as a damping
parameters:
  k: 7.5
elements:
  - {type: custom, between: [surface, ground], force: "k*e + k*v"}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
