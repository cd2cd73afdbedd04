# Scene whose model: names a system file
model: /etc/passwd
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
