# Scene whose model: is a mapping
model: {a: 1}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
