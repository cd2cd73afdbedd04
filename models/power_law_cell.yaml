name: power_law_cell
description: Power-law rheology of a living cell probed by an AFM tip, a stiff spring in series with a weak springpot of order 0.2 (as a stiffness network, N/m)
reference: "Fabry et al. 2001, Phys. Rev. Lett. 87, 148102 (power-law exponent 0.1-0.3 in cells); Alcaraz et al. 2003, Biophys. J. 84, 2071 (AFM, exponent ~0.2); stiffness values for a ~1 um contact (example)"
parameters:
  k: 0.1 N/m
  c_alpha: 0.002 N*s^0.2/m
  alpha: 0.2
elements:
  - {type: spring,    between: [surface, n1], k: k}
  - {type: springpot, between: [n1, ground],  c_alpha: c_alpha, alpha: alpha}
experiment: {type: dynamic, f_min: 0.1 Hz, f_max: 10 kHz, points: 120}
