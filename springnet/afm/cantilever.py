"""Cantilever and tip parameters (docs/physics.md §5, §7)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import SpringnetError

DEFAULT_Q = [220.0, 450.0, 750.0]
DEFAULT_RATIOS = [1.0, 6.27, 17.6]
MAX_Q = 1e8                  # vacuum cantilevers reach Q ~ 1e5; beyond 1e8 the drive force underflows
MAX_AMPLITUDE = 1.0          # m: AFM amplitudes are nm to um; beyond ~1e154 m, k A^2 overflows a double
MAX_DRIVE_RATIO = 100.0      # drive_frequency at most this x f0
MAX_RATIO = 1e4              # higher-mode frequency ratios are ~6.27, 17.6; beyond ~1e154, k r^2 overflows


def _positive(name: str, value, maximum: float = math.inf, unit: str = "") -> float:
    """``value`` as a positive finite float (at most ``maximum``), or a SpringnetError naming it (``name``:
    ``block.key``, e.g. ``cantilever.Q[0]``; the error's ``key`` is that key, for the line it was written on)."""
    key = name.split(".", 1)[-1].split("[")[0].split(" ")[0]
    try:
        v = float(value)
    except (TypeError, ValueError, OverflowError):
        raise SpringnetError(f"{name} must be a positive number", key=key) from None
    if not (0 < v < math.inf):
        raise SpringnetError(f"{name} = {v:g} must be positive and finite", key=key)
    if v > maximum:
        raise SpringnetError(f"{name} = {v:g}{unit} is above the {maximum:g}{unit} springnet accepts", key=key)
    return v


@dataclass
class Cantilever:
    k: float = 4.0                 # N/m, mode 1
    f0: float = 75e3               # Hz, mode 1 (drive at f0)
    Q: list = field(default_factory=lambda: list(DEFAULT_Q))
    free_amplitude: float = 100e-9  # m
    ratios: list = field(default_factory=lambda: list(DEFAULT_RATIOS))
    drive_frequency: float | None = None   # Hz, mode 1's drive (None: f0, at resonance)
    free_amplitude_2: float | None = None  # m, A_02: mode 2 driven at its resonance too (a bimodal drive)

    def __post_init__(self):
        self.Q = [_positive(f"cantilever.Q[{i}]", q, MAX_Q) for i, q in enumerate(self.Q)]
        if not 1 <= len(self.Q) <= 3:
            raise SpringnetError(f"cantilever.Q lists {len(self.Q)} quality factors; 1 to 3 modes are supported", key="Q")
        if len(self.ratios) < len(self.Q):
            raise SpringnetError(f"cantilever.frequency_ratios lists {len(self.ratios)} ratios for {len(self.Q)} modes",
                                 key="frequency_ratios")
        self.ratios = [_positive(f"cantilever.frequency_ratios[{i}]", r, MAX_RATIO)
                       for i, r in enumerate(self.ratios[:len(self.Q)])]
        if self.ratios[0] != 1.0:
            self.ratios = [1.0] + self.ratios[1:]
        self.k = _positive("cantilever.k", self.k)
        self.f0 = _positive("cantilever.f0", self.f0)
        self.free_amplitude = _positive("cantilever.free_amplitude", self.free_amplitude, MAX_AMPLITUDE, " m")
        if self.drive_frequency is not None:
            self.drive_frequency = _positive("cantilever.drive_frequency", self.drive_frequency,
                                             MAX_DRIVE_RATIO * self.f0, " Hz")
        if self.free_amplitude_2 is not None:
            if len(self.Q) < 2:
                raise SpringnetError("a bimodal drive (free_amplitude_2, or free_amplitude: [A_01, A_02]) needs "
                                     f"mode 2: cantilever.Q lists {len(self.Q)} quality factor (give 2 or 3, "
                                     "e.g. Q: [220, 450])", key="free_amplitude_2")
            try:
                a2 = float(self.free_amplitude_2)
            except (TypeError, ValueError, OverflowError):
                raise SpringnetError("cantilever.free_amplitude_2 must be a length (m)", key="free_amplitude_2") from None
            if not (0 <= a2 <= MAX_AMPLITUDE):
                raise SpringnetError(f"cantilever.free_amplitude_2 = {a2:g} m must be between 0 and "
                                     f"{MAX_AMPLITUDE:g} m (0: mode 2's drive off)", key="free_amplitude_2")
            self.free_amplitude_2 = a2

    @property
    def modes(self) -> int:
        return len(self.Q)

    @property
    def omega(self) -> float:
        return 2 * math.pi * self.f0

    def omegas(self):
        return [self.omega * r for r in self.ratios]

    def stiffnesses(self):
        return [self.k * r ** 2 for r in self.ratios]

    @property
    def f_drive(self) -> float:
        """Mode 1's drive frequency (Hz): drive_frequency, or f0."""
        return self.f0 if self.drive_frequency is None else self.drive_frequency

    @property
    def omega_drive(self) -> float:
        return 2 * math.pi * self.f_drive

    @property
    def drive_force(self) -> float:
        """F_1, so that mode 1's free steady amplitude at the drive frequency is free_amplitude
        (docs/physics.md §10): A_01 sqrt((k - m w_d^2)^2 + (m w_1 w_d / Q_1)^2), k A_01/Q_1 at resonance."""
        if self.drive_frequency is None:
            return self.k * self.free_amplitude / self.Q[0]
        r = self.f_drive / self.f0
        return self.k * self.free_amplitude * math.hypot(1.0 - r * r, r / self.Q[0])

    @property
    def free_phase(self) -> float:
        """Mode 1's free phase lag behind its drive (rad): atan2(c w_d, k - m w_d^2), pi/2 at resonance."""
        if self.drive_frequency is None:
            return math.pi / 2
        r = self.f_drive / self.f0
        return math.atan2(r / self.Q[0], 1.0 - r * r)

    @property
    def bimodal(self) -> bool:
        """Whether mode 2 is driven too (docs/physics.md §10): free_amplitude_2 given."""
        return self.free_amplitude_2 is not None

    @property
    def omega_drive_2(self) -> float:
        """Mode 2's drive (rad/s): its resonance w_2 (a bimodal drive)."""
        return self.omega * self.ratios[1] if len(self.ratios) > 1 else float("nan")

    @property
    def drive_force_2(self) -> float:
        """F_2 = k_2 A_02 / Q_2: mode 2's free steady amplitude at its resonance is free_amplitude_2."""
        if not self.bimodal:
            return 0.0
        return self.k * self.ratios[1] ** 2 * self.free_amplitude_2 / self.Q[1]

    @property
    def period(self) -> float:
        """The drive period 1/f_drive (1/f0 at resonance)."""
        return 1.0 / self.f_drive

    def as_dict(self):
        return {"k": self.k, "f0": self.f0, "Q": list(self.Q), "modes": self.modes,
                "free_amplitude": self.free_amplitude, "frequency_ratios": list(self.ratios),
                "drive_frequency": self.f_drive, "drive_force": self.drive_force,
                **({"free_amplitude_2": self.free_amplitude_2, "drive_frequency_2": self.omega_drive_2 / (2 * math.pi),
                    "drive_force_2": self.drive_force_2} if self.bimodal else {})}


@dataclass
class Tip:
    R: float = 10e-9
    hamaker: float = 2e-19
    a0: float = 0.2e-9

    def __post_init__(self):
        self.R = _positive("tip.R", self.R)
        self.a0 = _positive("tip.a0", self.a0)
        if self.hamaker != 0:
            self.hamaker = _positive("tip.hamaker (0 switches attraction off)", self.hamaker)

    @property
    def HR6(self) -> float:
        return self.hamaker * self.R / 6.0

    @property
    def contact_attraction(self) -> float:
        """|F_vdW| in contact, H R / (6 a0^2)."""
        return self.HR6 / self.a0 ** 2

    def as_dict(self):
        return {"R": self.R, "hamaker": self.hamaker, "a0": self.a0}
