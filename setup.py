"""springnet's build step: the package as pyproject.toml declares it, with its compiled kernels.

``pip install .`` builds the package and then compiles its tapping kernels -- the integrators (DOP853,
ExpDOP853, Radau IIA) and the generic sample (solver.kernels) -- into the build tree's
``springnet/solver/__pycache__`` in two parallel processes, so the installed package carries their machine
code and its first tapping run compiles nothing (a nonlinear network's own equations excepted). It costs
~2 minutes of CPU at install (two processes). ``SPRINGNET_BUILD_KERNELS=0`` skips it (the kernels are then compiled on
first use, or by ``springnet warmup``); an editable install (``pip install -e .``) skips it too, and a
compilation that fails only says so: the package still installs and compiles on first use.
"""
import os
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py


class BuildWithKernels(build_py):
    """build_py, then the kernels compiled into the build tree (see the module docstring)."""

    def run(self):
        super().run()
        if os.environ.get("SPRINGNET_BUILD_KERNELS", "1").strip() == "0" or getattr(self, "editable_mode", False):
            return
        # the build tree first, then whatever pip's isolated build environment put on the path (numba, numpy:
        # the project's own dependencies are not installed yet when it is built)
        path = [os.path.abspath(self.build_lib)] + [p for p in sys.path if p]
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(path), NUMBA_CACHE_DIR="")
        env.pop("NUMBA_DISABLE_JIT", None)
        groups = (["generic", "DOP853", "ExpDOP853"], ["Radau"])      # ~37 s and ~30 s of CPU
        print("springnet: compiling the tapping kernels into the package (~2 min of CPU) ...", flush=True)
        procs = [subprocess.Popen([sys.executable, "-m", "springnet.solver.kernels", *g], env=env,
                                  cwd=os.path.abspath(self.build_lib)) for g in groups]
        failed = [p.wait() for p in procs]
        if any(failed):
            print("springnet: compiling the kernels failed; they are compiled on first use instead", flush=True)


setup(cmdclass={"build_py": BuildWithKernels})
