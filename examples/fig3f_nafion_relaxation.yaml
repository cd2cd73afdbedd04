# Paper Fig. 3f: stress relaxation, 5 nm step at t = 20 us.
model: nafion
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
