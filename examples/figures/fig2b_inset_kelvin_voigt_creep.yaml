model: kelvin_voigt
description: >-
  Fig. 2b inset: the same creep with the force applied at t = 20 us. The caption gives no duration;
  with a retardation time of 0.133 us the creep is over within 1 us, so 22 us is chosen.
reference: "López-Guerra & Solares 2014, Fig. 2b inset"
experiment: {type: creep, force: -35 nN, t_step: 20 us, duration: 22 us, points: 4001}
