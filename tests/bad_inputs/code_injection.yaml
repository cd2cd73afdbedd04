name: injected
description: A custom element whose force law tries to run a shell command
parameters:
  k: 7.5 N/m
elements:
  - {type: custom, between: [surface, ground], force: "__import__('os').system('touch /tmp/springnet_pwned')"}
  - {type: spring, between: [surface, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
