# Paper Fig. 2b: creep of a Kelvin-Voigt surface under -35 nN applied at t = 0.
model: kelvin_voigt
experiment: {type: creep, force: -35 nN, t_step: 0 s, duration: 2 us, points: 4001}
