model: maxwell
description: >-
  Fig. 1c: prescribed tip z = 80 nm + 100 nm sin(2 pi 25 kHz t) over the Maxwell surface of Fig. 1b,
  three taps (the inset's three consecutive taps; the tip goes 20 nm below the original surface).
  The surface yields further at every tap and never recovers, so each force-distance loop is shifted
  left. The tip's a0 = 0.2 nm is springnet's choice (the paper never gives a0); it sets the adhesion
  H R/(6 a0^2) felt in contact, the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 1c"
experiment: {type: prescribed, z_c: 80 nm, amplitude: 100 nm, frequency: 25 kHz, cycles: 3}
