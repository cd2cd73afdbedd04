# Scene whose model: names a YAML file that is no model
model: secret_keys.yaml
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
