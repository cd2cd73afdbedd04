name: injected_attribute
description: A custom element whose force law reaches for a Python attribute
parameters:
  k: 7.5 N/m
elements:
  - {type: custom, between: [surface, ground], force: "e.__class__"}
  - {type: spring, between: [surface, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
