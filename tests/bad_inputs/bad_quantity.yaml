name: sls_bad_quantity
description: Standard linear solid with an unparsable unit on the first spring
parameters:
  k: 7.5 N/m
  c: 5e-5 N*s/m
elements:
  - {type: spring,  between: [surface, ground], k: "7.5 N//m"}
  - {type: spring,  between: [surface, n1],     k: k}
  - {type: dashpot, between: [n1, ground],      c: c}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
