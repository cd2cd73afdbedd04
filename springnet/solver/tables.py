"""The names the solver and the tip experiments share: the quadratures at the end of every phase's state,
the observables, and the scene's runtime parameters P (their order is the kernels' layout).

They live at the solver's floor so that nothing in ``springnet.solver`` needs ``springnet.afm``
(``afm.scene`` builds its scenes on them). Units: docs/format.md (quadratures and observables in SI).
"""
from __future__ import annotations

QUADRATURES = ["I", "K", "E_ts", "E_dash", "W_vdw", "virial", "contact_time",
               "W_ts_mode1", "W_drive1", "W_damp1"]
# a bimodal drive (docs/physics.md §10) adds mode 2's projections on its own drive and its energy terms
QUADRATURES_2 = ["I2", "K2", "virial2", "W_ts_mode2", "W_drive2", "W_damp2"]
OBSERVABLES = ["F_ts", "R_c", "surface", "tip", "gap", "F_vdw", "indentation", "tip_velocity"]
P_BASE = ["omega", "F1", "z_c", "HR6", "a0", "A_p"]


def p_index(name, mode=None):
    """The index in P of a base entry (P_BASE), or of mode ``mode``'s k, w or Q."""
    if mode is None:
        return P_BASE.index(name)
    return len(P_BASE) + 3 * mode + {"k": 0, "w": 1, "Q": 2}[name]
