model: kelvin_voigt
description: >-
  Fig. 2b: creep of a Linear Kelvin-Voigt surface (k = 7.5 N/m, c = 1e-6 N s/m) under -35 nN applied
  at t = 0, sampled evenly in log time for the single inflection point (retardation time c/k = 0.133
  us). The caption gives no duration: 5 us (37 retardation times) is chosen.
reference: "López-Guerra & Solares 2014, Fig. 2b"
experiment: {type: creep, force: -35 nN, t_step: 0 s, duration: 5 us, points: 2001, spacing: log}
