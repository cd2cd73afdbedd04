# Fit a standard linear solid to a force curve (force against base position, approach and retract), with
# the contact point and a baseline offset free (data: make_data.py, springnet's own ramp with 1 % noise;
# true values k_e = k = 7.5 N/m, c = 5e-5 N*s/m, contact point 2 nm, baseline 0.15 nN).
#   springnet fit examples/fit/sls_ramp.yaml --plot
model: sls
fit:
  free:
    k_e: [0.5 N/m, 50 N/m]
    k: [0.5 N/m, 50 N/m]
    c: [1e-6 N*s/m, 1e-3 N*s/m]
    contact_point: [-5 nm, 5 nm]     # where the surface is on the data's base axis (m)
    baseline: [-1 nN, 1 nN]          # a constant force offset of the data (N)
  data:
    # from and to are the data's (its first and lowest base); the lever and the tip as in the measurement
    - file: ramp.csv
      experiment: {type: ramp, velocity: 1 mm/s, cantilever: {k: 4 N/m}, tip: {hamaker: 0}}
