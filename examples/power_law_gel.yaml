# A power-law (fractional) material: a spring E0 in series with a springpot (c_alpha in Pa*s^alpha), the
# "fractional Maxwell" model cell and gel rheology reports (E(t) = E0 E_alpha(-(t/tau)^alpha), tau^alpha = c/E0;
# docs/physics.md §13-§14), indented by a 5 um sphere as examples/hydrogel_indentation.yaml is. In time-domain
# runs the springpot runs on a Maxwell ladder fitted over the ramp's band (summary.json: springpots).
#   springnet simulate examples/power_law_gel.yaml --plot
#   springnet fit examples/fit/gel_indentation.yaml --compare examples/hydrogel_indentation.yaml,examples/power_law_gel.yaml
name: power_law_gel
description: Fractional Maxwell material (E0 30 kPa, c_alpha 10 kPa*s^0.3, alpha 0.3), indented by a 5 um sphere
parameters:
  E0: 30 kPa            # the instantaneous modulus
  c: 10 kPa*s^0.3       # the springpot's coefficient (its unit follows alpha)
  alpha: 0.3            # the power-law exponent: 0 an elastic solid, 1 a fluid
elements:
  - {type: spring,    between: [surface, n1],     E: E0}
  - {type: springpot, between: [n1, ground],      c_alpha: c, alpha: alpha, tolerance: 1e-3}
experiment:
  type: ramp
  from: 1 um
  to: -2 um
  velocity: 10 um/s
  dwell: 0.1 s
  cantilever: {k: 0.5 N/m}
  indenter: {shape: sphere, R: 5 um, nu: 0.5}
  points: 401
