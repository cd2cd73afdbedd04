name: element_type_escape
description: An element type with a terminal escape sequence; the message shows it escaped
parameters: {k: 7.5 N/m}
elements:
  - {type: spring,  between: [surface, ground], k: k}
  - {type: "spr\e[31ming", between: [surface, ground], k: k}
experiment: {type: relaxation, displacement: -5 nm, t_step: 20 us, duration: 200 us}
