"""The names of the compiled integration methods (solver.kernels.integrator)."""
DOP853 = "DOP853"
RADAU = "Radau"
EXP = "ExpDOP853"       # DOP853 with a linear network's states propagated exactly (solver.expdop853)
METHOD_NAMES = {DOP853: "DOP853", RADAU: "Radau IIA", EXP: "ExpDOP853"}
