model: nafion
description: >-
  Fig. 3f: stress relaxation of the linearised Nafion model (parameters of Fig. 3d; topology read
  from the text, docs/physics.md §9): two relaxation times, the force of the Maxwell arm k2-c2 first
  rising, then falling; 5 nm step at t = 20 us.
reference: "López-Guerra & Solares 2014, Fig. 3f"
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us, points: 2001}
