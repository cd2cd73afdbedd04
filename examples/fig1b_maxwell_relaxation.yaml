# Paper Fig. 1b: stress relaxation of a Linear Maxwell surface held 5 nm down from t = 20 us.
model: maxwell
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
