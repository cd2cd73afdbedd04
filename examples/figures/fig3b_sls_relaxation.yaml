model: sls
description: >-
  Fig. 3b: stress relaxation of the standard linear solid (k_e = k = 7.5 N/m, c = 5e-5 N s/m): 75 nN
  at the step, relaxing to 37.5 nN held by k_e; 5 nm step at t = 20 us.
reference: "López-Guerra & Solares 2014, Fig. 3b"
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us, points: 2001}
