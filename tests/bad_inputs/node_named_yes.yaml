name: node_yes
description: A node called yes, unquoted (YAML reads it as true)
parameters: {k: 7.5 N/m, c: 5e-5 N*s/m}
elements:
  - {type: spring, between: [surface, ground], k: k}
  - {type: spring, between: [surface, yes], k: k}
  - {type: dashpot, between: [yes, ground], c: c}
