# A user-defined nonlinear spring (custom force law) in a Kelvin-Voigt arrangement, creeping under load.
name: cubic_kelvin_voigt
parameters: {k: 5 N/m, k3: 2e17 N/m^3, c: 1e-5 N*s/m}
elements:
  - {type: custom,  between: [surface, ground], force: "k*e + k3*e**3"}
  - {type: dashpot, between: [surface, ground], c: c}
experiment: {type: creep, force: -35 nN, t_step: 0 s, duration: 30 us, solver: {method: Radau, rtol: 1e-10}}
