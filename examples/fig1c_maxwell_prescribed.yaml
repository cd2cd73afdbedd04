# Paper Fig. 1c: prescribed tip z = 80 nm + 100 nm sin(2 pi 25 kHz t) over a Maxwell surface;
# the surface yields a little more at every tap and never recovers.
model: maxwell
experiment: {type: prescribed, z_c: 80 nm, amplitude: 100 nm, frequency: 25 kHz, cycles: 3}
