name: probe_is_ground
description: The fixed node given as the probe (the tip would push on nothing)
probe: ground
elements:
  - {type: spring,  between: [surface, ground], k: 1 N/m}
  - {type: dashpot, between: [surface, ground], c: 1e-5 N*s/m}
experiment: {type: relaxation, displacement: -5 nm, duration: 1 ms}
