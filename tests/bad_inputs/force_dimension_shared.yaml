name: force_dimension_shared
description: A bare-number stiffness of a spring used as a force in a custom law
parameters:
  k: 7.5
elements:
  - {type: spring, between: [surface, ground], k: k}
  - {type: custom, between: [surface, ground], force: "k"}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
