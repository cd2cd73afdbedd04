model: sls
description: >-
  Fig. 3b inset: the same relaxation with the step at t = 0, sampled evenly in log time to show the
  inflection points (one per relaxation time). Duration as the main panel (200 us).
reference: "López-Guerra & Solares 2014, Fig. 3b inset"
experiment: {type: relaxation, displacement: -5 nm, t_step: 0 s, duration: 200 us, points: 2001, spacing: log}
