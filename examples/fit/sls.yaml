# Fit a standard linear solid to a stress relaxation and a creep measured on the same sample
# (synthetic data from closed forms with 0.5 % noise: make_data.py; true values k_e = k = 7.5 N/m,
# c = 5e-5 N*s/m).   springnet fit examples/fit/sls.yaml --plot
model: sls
fit:
  free:
    k_e: [0.1 N/m, 100 N/m]
    k: [0.1 N/m, 100 N/m]
    c: [1e-7 N*s/m, 1e-2 N*s/m]
  starts: 4
  data:
    - {file: relaxation.csv, experiment: {type: relaxation, displacement: -5 nm, t_step: 0 s}}
    - {file: creep.csv, experiment: {type: creep, force: -35 nN, t_step: 0 s}}
