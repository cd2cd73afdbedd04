# Storage and loss stiffness of a three-arm generalized Maxwell model (exact transfer function).
model: generalized_maxwell
experiment: {type: dynamic, f_min: 100 Hz, f_max: 100 MHz, points: 300}
