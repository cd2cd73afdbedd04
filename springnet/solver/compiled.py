"""The compiled path: a run of the tapping engine in compiled integrators (numba).

The integrators -- DOP853 (solver.dop853), ExpDOP853 (solver.expdop853) and Radau IIA (solver.radau) --
and the generic sample (solver.generic: every linear network and both static laws) are ordinary modules,
compiled once per machine (by ``pip install``'s build step, or on first use) and cached beside them. A
run hands the integrator its sample as data: the layout L (the sample's entry points and phase sizes,
solver.kernel_api) and the parameters P. A nonlinear network or a custom law has generated functions
(afm.scene's source): they are written as a small module into the kernel cache folder
(``$SPRINGNET_CACHE``, default ``~/.cache/springnet``), named by a hash of their source, compiled on the
model's first run and loaded afterwards; they read every model parameter from P, so a sweep or a fit
over one compiles nothing new.
"""
from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

from .. import progress
from ..errors import SimulationError, SpringnetError
from .budget import Budget, WorkLimitExceeded
from .events import CHATTER_LIMIT, INSTANT

_t_import = time.perf_counter()
from .kernel_api import LAY  # noqa: E402 (numba's import, counted in the first run's compile_time_s)
from ..cachedir import cache_dir, damaged  # noqa: E402,F401 (the kernel cache folder)
_IMPORT_SECONDS = [time.perf_counter() - _t_import]      # added to the first stepper's load time, then 0

TRACKED = (0, 1, 6)        # F_ts, R_c, indentation (OBSERVABLES order)
_MODULES = {}
# every compiled function: IEEE arithmetic (a division by zero gives inf or nan, never a ZeroDivisionError
# raised out of compiled code; the integrators then reject the step and end with a SimulationError)
NJIT = """from numba import njit as _njit


def njit(*args, **kw):
    kw.setdefault("error_model", "numpy")
    return _njit(*args, **kw)
"""


from .kernels import BUILT, COMPILE_SECONDS, KERNEL_KINDS, compile_cost_table, compile_seconds  # noqa: F401 (its users')


def numba_folders(path: Path) -> list:
    """Where numba keeps its cache files of the module ``path``: ``__pycache__`` beside it, or with
    NUMBA_CACHE_DIR set a folder there (numba's own rule for naming it)."""
    import numba
    from numba.core.caching import UserProvidedCacheLocator
    out = [path.parent / "__pycache__"]
    if numba.config.CACHE_DIR:
        out.insert(0, Path(numba.config.CACHE_DIR) / UserProvidedCacheLocator.get_suitable_cache_subpath(str(path)))
    return out


def numba_files(path: Path) -> list:
    """numba's cache files of the module ``path`` (index .nbi, object code .nbc, their temporaries)."""
    files = []
    for folder in numba_folders(path):
        if folder.is_dir():
            files += sorted(folder.glob(path.stem + ".*"))
    return files


def purge(path: Path) -> None:
    """Remove a cached kernel module and numba's cache files of it and of its entry points (whatever they are:
    files or folders)."""
    from ..results import _discard
    entry = []
    folder = path.parent / "__pycache__"
    if folder.is_dir() and path.stem.startswith("scene_"):
        entry = sorted(folder.glob(f"kernel_api._c_*__m{path.stem[6:]}-*"))
    for f in [path, *numba_files(path), *entry]:
        _discard(f)


def available() -> bool:
    try:
        import numba  # noqa: F401
        return True
    except ImportError:
        return False


def sample_source(scene) -> str:
    """The generated sample module of a scene (a nonlinear network or a custom law): the scene's functions
    and their dispatchers by phase index (solver.kernel_api.SAMPLE_NAMES), which the integrators call
    through the entry points the module's ``SAMPLE`` dict makes (kernel_api.entry_points)."""
    names = list(scene.phases)
    phs = [scene.phases[k] for k in names]
    n = scene.n
    nnodes = len(phs[0].node_names)
    # the per-phase functions are inlined into their dispatchers (numba IR inlining): compiled once there,
    # instead of once each and again in every caller
    src = re.sub(r"^def ", "@njit(cache=True, inline='always')\ndef ", scene.source, flags=re.M)
    lines = ["import math\nimport numpy as np\n" + NJIT, src, ""]
    for fn, sig in (("rhs", "t, Y, P, ZG, out"), ("obs", "t, Y, P, ZG, out"),
                    ("pos", "t, Y, P, ZG, out"), ("event", "t, Y, P, ZG")):
        body = ["@njit(cache=True)", f"def {fn}_ph(ph, {sig}):"]
        for i, name in enumerate(names):
            body.append(f"    {'if' if i == 0 else 'elif'} ph == {i}:")
            body.append(f"        return {fn}_{name}({sig})")
        body.append(f"    return {fn}_{names[-1]}({sig})")
        lines.append("\n".join(body) + "\n")
    # phase switch with continuous node positions
    body = ["@njit(cache=True)", "def switch_ph(ph, t, Y, P, ZG):"]
    for i, name in enumerate(names):
        ph = phs[i]
        j = names.index(ph.next_phase)
        nxt = phs[j]
        body.append(f"    {'if' if i == 0 else 'elif'} ph == {i}:")
        off = 2 * n
        nq = ph.size(n) - off - ph.n_net
        body.append(f"        q = Y[{off + ph.n_net}:{off + ph.n_net + nq}].copy()")
        if nnodes:
            body.append(f"        pos = np.empty({nnodes})")
            body.append(f"        pos_{name}(t, Y, P, ZG[{i}], pos)")
            S = nxt.state_matrix
            for r in range(nxt.n_net):
                terms = " + ".join(f"{S[r, c]!r} * pos[{c}]" for c in range(S.shape[1]) if S[r, c] != 0) or "0.0"
                body.append(f"        Y[{off + r}] = {terms}")
            for k, node in enumerate(nxt.z_nodes):
                body.append(f"        ZG[{j}, {k}] = pos[{ph.node_names.index(node)}]")
        body.append(f"        Y[{off + nxt.n_net}:{off + nxt.n_net + nq}] = q")
        body.append(f"        return {j}")
    body.append("    return ph")
    lines.append("\n".join(body) + "\n")
    lines.append(_SAMPLE_TAIL)
    return "\n".join(lines)


_SAMPLE_TAIL = '''
@njit(cache=True)
def startband_ph(ph, P, ZG):
    return 0.0


SAMPLE = {"rhs_ph": rhs_ph, "obs_ph": obs_ph, "pos_ph": pos_ph, "event_ph": event_ph, "switch_ph": switch_ph,
          "startband_ph": startband_ph}
'''


def scene_layout(scene, entry) -> np.ndarray:
    """The layout array L of a generated sample (solver.kernel_api.LAY): ``entry`` its six entry points."""
    from .kernel_api import LAY
    phs = list(scene.phases.values())
    n = scene.n
    sizes = [ph.size(n) for ph in phs]
    L = np.zeros(LAY.HEADER + LAY.PER_PHASE * len(phs), dtype=np.int64)
    L[:6] = entry
    L[LAY.NPH], L[LAY.MAXSIZE], L[LAY.NMODE2], L[LAY.NNODES] = len(phs), max(sizes), 2 * n, len(phs[0].node_names)
    L[LAY.NQ], L[LAY.ZCOL] = len(scene.quadratures), max(max(ph.nz for ph in phs), 1)
    for i, ph in enumerate(phs):
        L[LAY.HEADER + 4 * i:LAY.HEADER + 4 * i + 4] = (
            sizes[i], 1 if (ph.in_contact and not scene.static) else 0, 1 if ph.in_contact else 0,
            1 if ph.exit_direction < 0 else -1)
    return L


def load_module(scene=None, source=None, fresh=False):
    """Import (compiling on first use, from the disk cache afterwards) a compiled scene module.

    The module file is written atomically (a temporary name, then a rename), so a concurrent process
    never reads half of it; a file whose content is not the expected source (truncated, damaged) is
    written again. ``fresh``: discard the cached entry and its numba cache first."""
    import numba
    source = source if source is not None else sample_source(scene)
    key = hashlib.sha256((source + numba.__version__ + sys.version).encode()).hexdigest()[:20]
    if key in _MODULES and not fresh:
        return _MODULES[key]
    path = cache_dir() / f"scene_{key}.py"
    if fresh:
        purge(path)
    for folder in numba_folders(path):          # numba's cache folder must be a folder
        if os.path.lexists(folder) and not folder.is_dir():
            damaged(folder, "not a folder")
    try:
        intact = path.read_text() == source
    except (OSError, UnicodeDecodeError):
        intact = False
    if not intact:
        if os.path.lexists(path):       # a damaged entry (or a folder in its place): its numba cache goes too
            damaged(path, "not the module's source")
            purge(path)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        try:
            tmp.write_text(source)
            os.replace(tmp, path)
        except OSError as err:
            raise SpringnetError(f"cannot write the kernel cache {path}: {err.strerror or err}") from None
    name = f"springnet_scene_{key}"
    spec = importlib.util.spec_from_file_location(name, path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod        # numba's disk cache resolves functions through sys.modules
    spec.loader.exec_module(mod)
    mod.__springnet_path__ = path
    _MODULES[key] = mod
    return mod


_LOADED = set()


def will_compile(mod, function: str) -> bool:
    """Whether numba has no cached machine code of ``function`` of this module yet (a first run)."""
    path = getattr(mod, "__springnet_path__", None)
    if path is None or (path, function) in _LOADED:
        return False
    _LOADED.add((path, function))        # loaded (or compiled) in this process from here on
    return not any(f.name.startswith(f"{path.stem}.{function}-") and f.suffix == ".nbi" for f in numba_files(path))


LOCK_WAIT = 600.0     # s: how long a process waits for another one compiling the same kernel


@contextlib.contextmanager
def compile_lock(mod):
    """Hold the cache entry's lock file while numba compiles it, so that concurrent processes (a sweep's
    workers, parallel test workers, two terminals) compile a kernel once and the others load it. The
    wait is bounded (LOCK_WAIT); without file locks (no fcntl) or a lock file, nothing is held."""
    path = getattr(mod, "__springnet_path__", None)
    try:
        import fcntl
        handle = _lock_file(path.with_suffix(".lock")) if path is not None else None
    except ImportError:
        handle = None
    if handle is None:
        yield
        return
    with handle:
        deadline = time.monotonic() + LOCK_WAIT
        while True:
            try:
                fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
                break
            except OSError:
                if time.monotonic() > deadline:     # a stuck holder: compile here instead of waiting on
                    break
                time.sleep(0.2)
        try:
            yield
        finally:
            try:
                fcntl.flock(handle, fcntl.LOCK_UN)
            except OSError:
                pass


def _lock_file(lock: Path):
    """The lock file open for appending (its content is never read); something else in its place (a
    folder, say) is discarded and the file made again; None if that fails too."""
    for attempt in (0, 1):
        try:
            if os.path.lexists(lock) and not lock.is_file():
                raise IsADirectoryError(f"{lock} is not a file")
            return open(lock, "a")
        except OSError as err:
            if attempt or not os.path.lexists(lock):
                return None
            damaged(lock, type(err).__name__)
    return None


def warm_module(mod, source, warm):
    """``warm(mod)``: the first calls of a compiled module, which load numba's cache (under the entry's
    compile lock). A cache entry that fails to load (a damaged numba cache file: 'invalid load key', ...)
    is discarded and rebuilt, said once on stderr."""
    try:
        with compile_lock(mod):
            warm(mod)
    except Exception as err:  # noqa: BLE001 - whatever a damaged cache raises; rebuilt below
        path = getattr(mod, "__springnet_path__", None)
        damaged(path, type(err).__name__)       # (purged with numba's files by load_module(fresh=True))
        fresh = load_module(source=source, fresh=True)
        with compile_lock(fresh):
            warm(fresh)


class CompiledStepper:
    """Same phases, events and restarts as the scipy path, integrated in compiled code."""

    name = "compiled"

    def __init__(self, machine, rtol=1e-9, atol=None, max_step=None, method="DOP853", fast_modes=False,
                 budget=None, steps_per_period=None):
        if not available():
            raise SpringnetError("solver.backend compiled needs numba (pip install numba)")
        from .methods import EXP
        if method not in ("DOP853", "Radau", EXP):
            raise SpringnetError(f"the compiled backend integrates with DOP853 or Radau (and {EXP} for linear networks), "
                                 f"not '{method}'")
        self.method = method
        self.budget = budget if budget is not None else Budget()
        self.steps_per_period = steps_per_period      # a tighter per-call bound than the budget's (auto DOP853)
        radau = method == "Radau"
        self.m = machine
        scene = machine.scene
        t0 = time.perf_counter()
        from .generic_data import QS_THRESHOLD, linear_data, pack, reduce_stiff
        model = scene.model
        data = None if model.spec.is_static else linear_data(model)
        self.maps = None
        if data is not None and fast_modes:
            data, self.maps = reduce_stiff(data, machine.period)
        self.fast_modes = "every mode integrated"
        if self.maps is not None:
            self.fast_modes = (f"quasi-static: {sum(data['eliminated'])} network modes faster than {QS_THRESHOLD:g}/T "
                               "follow their input (to second order), their relaxation at release accounted for")
        exact = method == EXP
        if exact and data is None and not model.spec.is_static:
            raise SpringnetError(f"solver.method {EXP} needs a linear network or a static sample law (the exact "
                                 "propagator of the linear states)")
        bimodal = getattr(scene, "bimodal", False)
        self.generated = not (model.spec.is_static or data is not None)
        if not self.generated:
            self.kernel = "generic (linear network matrices / static law)"
            if self.maps is not None:
                self.kernel += "; " + self.fast_modes
            if exact and bimodal:
                raise SpringnetError(f"solver.method {EXP} does not drive mode 2: a bimodal drive runs on DOP853 or Radau")
            self.P = pack(model, machine.P, scene.n, scene.prescribed, data, bimodal=bimodal)
            if exact:
                from .expdop853 import pack as pack_exact
                self.P = pack_exact(self.P, machine.period)      # raises expdop853.Unavailable
                self.kernel += "; linear states propagated exactly, cantilever modes in Lawson form (ExpDOP853)"
        else:
            self.kernel = "generated (nonlinear network)"
            self._source = sample_source(scene)
            self.P = np.asarray(machine.P, dtype=float)
        if radau:
            self.kernel += ", Radau IIA"
        self.scene = scene
        self.names = list(scene.phases)
        self.rtol = float(rtol)
        self.L = self._layout()          # (compiles or loads the sample's entry points)

        self.maxsize = int(self.L[LAY.MAXSIZE])
        self.ATOL = np.zeros((len(self.names), self.maxsize))
        for i, name in enumerate(self.names):
            a = atol(name) if callable(atol) else np.full(self.maxsize, 1e-12 if atol is None else atol)
            a = np.broadcast_to(np.asarray(a, dtype=float), (scene.phases[name].size(scene.n),)).copy()
            if self.maps is not None:
                a = self._to_kernel(i, a, atol_vector=True)
            self.ATOL[i, :a.size] = a
        if exact:          # the exactly propagated states have no truncation error: outside the error norm
            from .expdop853 import exact_components
            for i, idx in enumerate(exact_components(self.P, scene.n)):
                self.ATOL[i, idx] = np.inf
        self.max_step = float(max_step or machine.period / 50)
        self.ZG = np.zeros((len(self.names), max(max(ph.nz for ph in scene.phases.values()), 1)))
        self.TOL = np.array([machine.tol["gap"], machine.tol["force"]])
        self.NUDGE = np.array([machine.nudge["gap"], machine.nudge["force"]])
        self.RATETOL = np.array([machine.rate_tol["gap"], machine.rate_tol["force"]])
        self.h = 1e-3 * machine.period
        self.stats = np.zeros(8)
        self._warm(scene)
        self.load_time = time.perf_counter() - t0 + _IMPORT_SECONDS[0]
        _IMPORT_SECONDS[0] = 0.0
        self.budget.exclude(self.load_time)         # a first run's compilation is not the run's work

    # -- quasi-static fast modes: the kernel's network states are the slow modal amplitudes
    def _to_kernel(self, ph, Y, atol_vector=False):
        n2 = 2 * self.m.n
        nfull = self.m.phase(self.names[ph]).n_net
        Ws, Vs, U = self.maps[ph]
        y = Y[n2:n2 + nfull]
        if atol_vector:
            eta = np.full(Ws.shape[0], float(np.min(y)) if y.size else 0.0)
        else:
            eta = Ws @ y
        return np.concatenate([Y[:n2], eta, Y[n2 + nfull:]])

    def _from_kernel(self, ph, buf, t):
        m = self.m
        n2 = 2 * m.n
        Ws, Vs, U = self.maps[ph]
        ns = Ws.shape[0]
        eta = buf[n2:n2 + ns]
        w = self._tip(t, buf[:n2])
        y = Vs @ eta + U @ w
        q = buf[n2 + ns:n2 + ns + 10]
        return np.concatenate([buf[:n2], y, q])

    def _tip(self, t, modes):
        from .tables import p_index
        P = self.m.P
        if self.m.scene.prescribed:
            w = P[p_index("omega")]
            A = P[p_index("A_p")]
            return np.array([P[p_index("z_c")] + A * np.sin(w * t), A * w * np.cos(w * t)])
        n = self.m.n
        return np.array([P[p_index("z_c")] + modes[:n].sum(), modes[n:2 * n].sum()])

    def _layout(self):
        """The run's layout L: the sample's entry points (the generic sample's, or the generated module's,
        compiled on the model's first run) and its phases."""
        from .kernel_api import entry_points
        if not self.generated:
            from .generic import SAMPLE, layout
            from .kernels import is_compiled
            if not is_compiled(SAMPLE["rhs_ph"]):
                progress.say(f"compiling the generic sample (once per machine, ~{compile_seconds('generic')} s; "
                             "pip install compiles it beforehand)")
            return layout(self.P)
        c_source = getattr(self.scene, "c_source", None)
        if c_source is not None:
            from . import csample
            entry = csample.entry_points(c_source)
            if entry is not None:
                self.kernel = self.kernel.replace("generated (nonlinear network)", "generated (nonlinear network, C)")
                return scene_layout(self.scene, entry)
        self.mod = load_module(source=self._source)
        if will_compile(self.mod, "rhs_ph"):
            progress.say(f"compiling this model's equations (its first run on this machine, ~{compile_seconds('generated')} s; "
                         f"cached in {self.mod.__springnet_path__.parent})")
        box = []

        def warm(mod):
            self.mod = mod
            box[:] = [entry_points("m" + mod.__springnet_path__.stem[6:], mod.SAMPLE)]
        warm_module(self.mod, self._source, warm)
        return scene_layout(self.scene, box[0])

    def _warm(self, scene):
        """The integrator (compiled by the package's build step or on its first use, then loaded from its
        cache), and a first call of it and of its peak refinement, so that run times exclude loading."""
        from . import kernels
        k = kernels.integrator(self.method)
        self._advance, self._refine = k["advance"], k["refine"]
        self._call(0, 0.0, np.zeros(self.maxsize), 0.0, np.zeros(0), False, 1)
        Y0 = np.zeros(self.maxsize)
        self._refine(self.L, 0, 0.0, 1e-3 * self.m.period, Y0, self.P.copy(), self.ZG.copy(), 0, 0.0,
                     1e-3 * self.m.period)

    @property
    def nfev(self):
        return int(self.stats[0])

    @property
    def steps(self):
        return int(self.stats[1])

    def _call(self, ph, t, Y, t_end, times, track, max_work, extra=None, capacity=0):
        """One kernel call. ``extra``: (t_from, spacing, gap) of the extra samples (at events, and near
        the surface), into a buffer of ``capacity`` columns."""
        m = self.m
        T = times.size
        samp_obs = np.zeros((8, T))
        samp_Y = np.zeros((2 * m.n, T))

        nn = int(self.L[LAY.NNODES])
        samp_pos = np.zeros((nn, T))
        samp_ph = np.zeros(T, dtype=np.int64)
        best = np.full(len(TRACKED), -np.inf)
        best_state = np.zeros((len(TRACKED), 4 + self.maxsize))
        cap = int(capacity) if extra is not None else 0
        ev = (np.zeros((9, cap)), np.zeros((2 * m.n, cap)), np.zeros((nn, cap)), np.zeros(cap, dtype=np.int64),
              np.array([*(extra if extra is not None else (np.inf, 1.0, -np.inf)), 0.0]))
        # the machine's Newton guesses are shared with the Python-side helpers
        for i, name in enumerate(self.names):
            zg = m.zg[name]
            self.ZG[i, :zg.size] = zg
        out = self._advance(self.L, ph, t, Y, t_end, self.P, self.ZG, self.h, self.rtol, self.ATOL, self.max_step,
                               self.TOL, self.NUDGE, self.RATETOL, m.period, times, samp_obs, samp_Y,
                               samp_pos, samp_ph, 0, track, best, best_state, self.stats,
                               float(CHATTER_LIMIT), INSTANT, int(max_work), *ev)
        for i, name in enumerate(self.names):
            m.zg[name][:] = self.ZG[i, :m.zg[name].size]
        self._extra = ev
        return out, (samp_obs, samp_Y, samp_pos, samp_ph, best, best_state)

    def _in_contact(self):
        """Whether each kernel phase (by index) is a contact phase: samples' phase indices -> contact flags."""
        if getattr(self, "_contact_flags", None) is None:
            self._contact_flags = np.array([self.m.phase(nm).in_contact for nm in self.names], dtype=bool)
        return self._contact_flags

    def _extra_samples(self):
        """The extra samples of the last call (springnet.afm.observables.extra_samples' layout)."""
        ev_obs, ev_Y, ev_pos, ev_ph, ctl = self._extra
        k = min(int(ctl[3]), ev_ph.size)
        phases = ev_ph[:k] % 8
        return {"t": ev_obs[8, :k].copy(), "obs": ev_obs[:8, :k].copy(), "modes": ev_Y[:, :k].copy(),
                "nodes": ev_pos[:, :k].copy() if ev_pos.shape[0] else None, "kind": ev_ph[:k] // 8,
                "contact": self._in_contact()[phases],
                "lost": int(ctl[3]) - k}

    def _fail(self, status, name, t0, t, Y, max_work):
        """A kernel status other than 0 as a SimulationError that says where and why."""
        m = self.m
        where = m.describe(name, t, Y)
        if status == 2:
            raise SimulationError(f"chattering: more than {CHATTER_LIMIT} contact/release events within "
                                  f"{INSTANT:g} periods at t = {t:.9g} s ({where}); the tip grazes the surface with "
                                  "no consistent contact state")
        if status == 3:
            if m.not_finite(name, t, Y):
                raise SimulationError(f"the equations give a non-finite value at t = {t:.9g} s ({where}): a force law "
                                      "overflows there (e.g. an exponential of a deep indentation)")
            hint = ("" if self.method == "Radau" else
                    f" ({m.why_stiff(name)[0]}: try solver: {{method: Radau}})")
            raise SimulationError(f"the compiled integrator's step size underflowed at t = {t:.9g} s ({where})" + hint)
        if status == 4:
            periods = (t - t0) / m.period
            cause, advice, key = m.why_stiff(name)
            hint = advice or ("try solver: {method: Radau}, or raise solver.max_steps_per_period" if self.method != "Radau"
                              else "raise solver.max_steps_per_period if this is expected")
            err = WorkLimitExceeded(
                f"the {self.method} integrator needed more than {max_work} steps for {max(periods, 0):.3g} drive "
                f"periods and stopped at t = {t:.9g} s ({where}): {cause}; {hint}",
                kind="steps", t=t, state=(name, Y))
            err.key = key
            raise err
        raise SimulationError(f"the compiled integrator stopped with status {status} at t = {t:.9g} s")

    def advance_window(self, name, t, Y, t_end, sample_times=None, track=False, trial=False, extra=None):
        """Integrate to t_end; ``sample_times``: samples (and with ``track`` the refined peaks);
        ``extra``: (t_from, spacing, gap): also samples at every contact and release from t_from on
        and near the surface at most ``spacing`` apart (samples["extra"])."""
        m = self.m
        ph = self.names.index(name)
        buf = np.zeros(self.maxsize)
        Yk = self._to_kernel(ph, Y) if self.maps is not None else Y
        buf[:Yk.size] = Yk
        times = np.asarray(sample_times if sample_times is not None else np.zeros(0), dtype=float)
        self.budget.check(t)
        max_work = self.budget.max_work(t_end - t, m.period, self.steps_per_period)
        ev0 = self.stats[3]
        capacity = 0
        if extra is not None:
            span = max(t_end - max(t, extra[0]), 0.0) / m.period
            capacity = int(span * m.period / extra[1]) + 4 * int(min(max_work, 5000 * (span + 1))) + 256
        (ph, t_out, h, ns, status), (sobs, sY, spos, sph, best, best_state) = self._call(
            ph, t, buf, t_end, times, bool(track), max_work, extra, capacity)
        m.events += int(self.stats[3] - ev0)
        m.max_chatter_run = max(m.max_chatter_run, int(self.stats[5]))
        name = self.names[ph]
        if status != 0:
            Y = self._from_kernel(ph, buf, t_out) if self.maps is not None else buf[:m.phase(name).size(m.n)].copy()
            self._fail(status, name, t, t_out, Y, max_work)
        self.h = h
        if self.maps is not None:
            Y = self._from_kernel(ph, buf, t_out)
        else:
            size = m.phase(name).size(m.n)
            Y = buf[:size].copy()
        samples = None
        if times.size:
            contact = self._in_contact()[sph]
            node_names = m.phase(self.names[0]).node_names
            peaks = {}
            if track:
                for w, which in enumerate(TRACKED):
                    if not np.isfinite(best[w]):
                        peaks[which] = np.nan
                        continue
                    t0, hh, pph, tcut = best_state[w, :4]
                    pph = int(pph)
                    n = int(self.L[LAY.HEADER + LAY.PER_PHASE * pph])
                    Y0 = best_state[w, 4:4 + n].copy()
                    Yb = np.zeros(self.maxsize)
                    Yb[:n] = Y0
                    peaks[which] = self._refine(self.L, pph, t0, hh, Yb, self.P, self.ZG, which, t0, tcut)
            samples = {"obs": sobs, "contact": contact, "modes": sY, "node_names": node_names,
                       "nodes": spos if len(node_names) else None, "peaks": peaks}
        if extra is not None:
            samples = samples or {"node_names": m.phase(self.names[0]).node_names}
            samples["extra"] = self._extra_samples()
        return name, Y, samples
