model: wiechert
description: >-
  Fig. 3d: stress relaxation of the Wiechert model (k_e = 20, k1 = 10, k2 = 5 N/m, c1 = 1e-5, c2 =
  1e-4 N s/m): two relaxation times, c1/k1 = 1 us and c2/k2 = 20 us; 5 nm step at t = 20 us.
reference: "López-Guerra & Solares 2014, Fig. 3d"
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us, points: 2001}
