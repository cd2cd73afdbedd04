"""The robustness tests' fixture: a fast stand-in for the tapping engine (helpers: robust_helpers.py)."""
from __future__ import annotations

import numpy as np
import pytest


@pytest.fixture
def fake_engine(monkeypatch):
    """Replace the setpoint search of TipRun by an instant, deterministic stand-in.

    ``fake_engine.fail(lambda tr, target: message or None)`` makes chosen points raise SimulationError;
    ``fake_engine.calls`` records (f0, cantilever k, model parameters, target) of every point."""
    from springnet.errors import SimulationError
    from springnet.experiments.tapping import TipRun

    class Engine:
        calls = []
        rule = staticmethod(lambda tr, target: None)
        steady = staticmethod(lambda tr, target: True)

        def fail(self, rule):
            self.rule = rule

    engine = Engine()

    def z_c_for_setpoint(self, target, z_guess=None, xtol=None, z_second=None, warm=False, ftol=1e-7,
                         results=None, budget=None, neighbours=None):
        params = dict(self.model.network.parameters) if self.model.network is not None else {}
        engine.calls.append((self.cant.f0, self.cant.k, params, target))
        message = engine.rule(self, target)
        if message:
            raise SimulationError(message)
        z = target * self.cant.free_amplitude
        summary = {"amplitude": target * self.cant.free_amplitude, "phase_deg": 90.0 * target, "setpoint": target,
                   "dissipated_energy": 1e-17 * self.cant.f0 / 75e3, "z_c": z,
                   "steady_state": bool(engine.steady(self, target)), "periods": 10,
                   "solver_stats": {"run_time_s": 0.0}}
        self.last_state = ("free", np.zeros(2))
        if results is not None:
            results[z] = (summary, {}, self.last_state)
        return z, 1

    monkeypatch.setattr(TipRun, "z_c_for_setpoint", z_c_for_setpoint)
    return engine
