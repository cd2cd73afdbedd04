"""springnet: viscoelastic spring-dashpot networks probed like an AFM.

    import springnet
    m = springnet.load("sls")
    r = m.relaxation(displacement="-5 nm", t_step="20 us", duration="200 us")
    r.timeseries["force"], r.summary, r.to_csv("out.csv"), r.plot("figs/")
"""
from .errors import SpringnetError, SimulationError
from .api import Model, load, loads, from_dict, presets, apply_overrides
from .results import Result

__version__ = "0.1.0"
__all__ = ["SpringnetError", "SimulationError", "Model", "Result", "load", "loads", "from_dict",
           "presets", "apply_overrides", "__version__"]
