# Scene: a spectrum at given frequencies, one of them negative
model: sls
experiment:
  type: dynamic
  frequencies: [1 kHz, -2 kHz]
