model: maxwell
description: >-
  Fig. 1 (text): the Linear Maxwell surface of Fig. 1b under the tapping cantilever of the other
  figures. The text says a Maxwell sample never reaches a steady tapping state: with no spring to
  ground (zero static stiffness) every contact yields the surface further, so no orbit with contact
  repeats. The tip interaction's a0 = 0.2 nm is springnet's choice (the paper never gives a0); it sets
  the adhesion force H R / (6 a0^2) at the minimum of every force-distance curve.
reference: "López-Guerra & Solares 2014, Fig. 1 (text)"
experiment:
  type: tapping
  z_c: 80 nm
  cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220, 450, 750], free_amplitude: 100 nm}
  tip: {R: 10 nm, hamaker: 2e-19 J, a0: 0.2 nm}
