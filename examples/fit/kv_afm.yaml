# Fit a Kelvin-Voigt sample's k and c to what an AFM measures: the dissipated energy and the phase vs
# setpoint at one drive frequency (afm.csv: make_data.py; true values k = 7.5 N/m, c = 1e-6 N*s/m).
#   springnet fit examples/fit/kv_afm.yaml --plot --workers 2
model: kelvin_voigt
fit:
  free: {k: [1 N/m, 50 N/m], c: [1e-7 N*s/m, 1e-5 N*s/m]}
  start: {k: 5 N/m, c: 2e-6 N*s/m}
  data:
    - file: afm.csv
      experiment:
        type: sweep
        base: {type: tapping, cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220], free_amplitude: 100 nm}}
