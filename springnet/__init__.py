"""springnet: viscoelastic spring-dashpot networks probed like an AFM.

    import springnet
    m = springnet.load("sls")
    r = m.relaxation(displacement="-5 nm", t_step="20 us", duration="200 us")
    r.timeseries["force"], r.units["force"], r.summary, r.to_csv("out.csv"), r.plot("figs/")
    r.to_dataframe()                    # with pandas installed
    springnet.read_csv("out.csv")       # {name: SI array}; headers "name [unit]"
"""
import importlib as _importlib

from .errors import SpringnetError, SimulationError

# The API is imported on first use (PEP 562), so that ``import springnet`` and the command line's
# start import no sympy, pint, scipy or numba: ``springnet presets`` and ``--help`` stay fast.
_LAZY = {"Model": ".api", "load": ".api", "loads": ".api", "from_dict": ".api", "presets": ".api",
         "apply_overrides": ".api", "Result": ".results", "read_csv": ".io.columns", "fit": ".fitting.api"}


def __getattr__(name):
    if name not in _LAZY:
        raise AttributeError(f"module 'springnet' has no attribute '{name}'")
    value = getattr(_importlib.import_module(_LAZY[name], __name__), name)
    if name == "fit":
        # springnet.fit is the function; its package's modules stay importable by their full names
        # (``import springnet.fitting.spec as s`` looks them up under the function's __name__)
        value.__name__ = "springnet.fitting"
    globals()[name] = value
    return value


def __dir__():
    return sorted(set(globals()) | set(_LAZY))


__version__ = "0.1.0"
__all__ = ["SpringnetError", "SimulationError", "Model", "Result", "load", "loads", "from_dict",
           "presets", "apply_overrides", "read_csv", "fit", "__version__"]
