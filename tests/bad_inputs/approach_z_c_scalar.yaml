# Scene: an approach with a single z_c (the grid is {from, to, step})
model: sls
experiment:
  type: approach
  z_c: 10 nm
