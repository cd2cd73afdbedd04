# Fit a standard linear solid material (moduli in Pa, viscosity in Pa*s) to an indentation force curve: a 5 um
# sphere pressed 2 um into a hydrogel and withdrawn, with the contact point and a baseline offset free (data:
# make_data.py, springnet's own indentation ramp with 1 % noise; true values E_inf = 10 kPa, E_arm = 20 kPa,
# eta = 200 Pa*s, contact point 0.3 um, baseline 1 nN).
#   springnet fit examples/fit/gel_indentation.yaml --plot
model: ../hydrogel_indentation.yaml
fit:
  free:
    E_inf: [1 kPa, 100 kPa]
    E_arm: [1 kPa, 100 kPa]
    eta: [10 Pa*s, 10000 Pa*s]
    contact_point: [-1 um, 1 um]     # where the surface is on the data's base axis (m)
    baseline: [-10 nN, 10 nN]        # a constant force offset of the data (N)
  data:
    # from and to are the data's (its first and lowest base); the lever and the indenter as in the measurement
    - file: indentation.csv
      experiment: {type: ramp, velocity: 10 um/s, dwell: 0.1 s, cantilever: {k: 0.5 N/m},
                   indenter: {shape: sphere, R: 5 um, nu: 0.5}}
