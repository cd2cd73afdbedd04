model: sls
description: >-
  Fig. S2 (Supporting Information): creep of the SLS of Fig. 3b under the -35 nN of Fig. 2b, applied
  at t = 20 us (the time of the relaxation panels; the text gives none). The surface moves at once
  by F/(k_e + k) = 2.33 nm (the springs' immediate response), then creeps to F/k_e = 4.67 nm.
reference: "López-Guerra & Solares 2014, Supporting Information, Fig. S2"
experiment: {type: creep, force: -35 nN, t_step: 20 us, duration: 200 us, points: 4001}
