# Scene: relaxation of a shipped preset whose name is misspelled
model: slss
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
