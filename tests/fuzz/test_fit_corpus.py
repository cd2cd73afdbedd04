"""A corpus of hostile fit files and data files (issues 17 and 18), each run through `springnet fit` with the
fuzzer's harness (fuzz_helpers.run_cli: in-process, under its time bound) and judged by its contract
(fuzz_helpers.judge): a success, or one clear `error:` line, exit 2 — never a traceback, exit 3 or a hang.

For `springnet fit` exit 1 is a result too (the fit did not converge, or a --compare candidate failed: fit.json
or compare.json written, `warning:` lines only: fuzz_helpers.EXIT_1), and here no Python warning may reach the
user (a CLI run would print numpy's RuntimeWarnings with their source lines). Every case counts in the
fuzzer's session report (fuzz_helpers.record).

Every class of issue 18's fit items is here: tolerances, sigmas and weights at the ends of double precision,
an over-parameterised model (alone and in --compare), huge standard errors, FIFOs and devices as files,
malformed cells ('7_5', other scripts' digits, hex, empty, beyond double precision), condition columns,
custom-law bounds, non-uniform grids, one-row data; and the bad fit files of tests/fit/test_bad_fit_files.py's
kinds (bounds, starts, work bounds, data keys)."""
from __future__ import annotations

import json
import os
import re

import numpy as np
import pytest

import fuzz_helpers as fh

pytestmark = pytest.mark.fuzz

T = np.linspace(0.0, 200e-6, 41)
D, TRUE = -5e-9, (7.5, 7.5, 5e-5)


def _relax(t, k_e=7.5, k=7.5, c=5e-5):
    return -D * (k_e + k * np.exp(-t * k / c))


def _csv(columns: dict, comment="# synthetic SLS relaxation\n") -> str:
    names = list(columns)
    rows = np.column_stack([np.asarray(columns[n], dtype=float) for n in names])
    return comment + ",".join(names) + "\n" + "".join(",".join(repr(float(v)) for v in r) + "\n" for r in rows)


GOOD_CSV = _csv({"t [us]": T * 1e6, "force [nN]": _relax(T) * 1e9 * (1 + 0.003 * np.sin(np.arange(T.size)))})
FREE = "  free: {k_e: [0.1 N/m, 100 N/m], k: [0.1 N/m, 100 N/m], c: [1e-7 N*s/m, 1e-2 N*s/m]}\n"
ENTRY = "    - {file: r.csv, experiment: {type: relaxation, displacement: -5 nm}}\n"


def fit_text(free=FREE, extra="", data=ENTRY, top="model: sls\n"):
    return top + "fit:\n" + free + extra + "  data:\n" + data


def cells(column_text):
    """A relaxation file whose force column holds ``column_text`` in its third row."""
    lines = GOOD_CSV.splitlines()
    head, rows = lines[:2], lines[2:]
    t, _ = rows[2].split(",")
    rows[2] = f"{t},{column_text}"
    return "\n".join(head + rows) + "\n"


def sigma_csv(sigma, unit="nN"):
    cols = {"t [us]": T * 1e6, "force [nN]": _relax(T) * 1e9 * (1 + 0.003 * np.sin(np.arange(T.size)))}
    cols[f"sigma [{unit}]" if unit else "sigma"] = np.full(T.size, sigma)
    return _csv(cols)


CUBIC = ("name: cubic\nparameters: {k: 5 N/m, k3: 2e17, c: 1e-5 N*s/m}\nelements:\n"
         "  - {type: custom, between: [surface, ground], force: \"k*e + k3*e**3\"}\n"
         "  - {type: dashpot, between: [surface, ground], c: c}\n")
TC = np.linspace(0, 30e-6, 11)
CREEP_CSV = _csv({"t [us]": TC * 1e6, "surface [nm]": -35e-9 / 5 * (1 - np.exp(-TC * 5 / 1e-5)) * 1e9})
AFM_BASE = "{type: tapping, cantilever: {k: 4 N/m, f0: 75 kHz, Q: [220], free_amplitude: 100 nm}}"
AFM_FIT = ("model: kelvin_voigt\nfit:\n  free: {c: [1e-7 N*s/m, 1e-5 N*s/m]}\n  data:\n"
           f"    - {{file: afm.csv, experiment: {{type: sweep, base: {AFM_BASE}VARY}}}}\n")
F3 = np.array([1e3, 12e3, 23e3])
SPECTRUM = _csv({"frequency [kHz]": F3 / 1e3, "storage [N/m]": [7.5] * 3, "loss [N/m]": 2 * np.pi * F3 * 1e-6})
DYN_FIT = ("model: kelvin_voigt\nfit:\n  free: {k: [0.1 N/m, 100 N/m], c: [1e-7 N*s/m, 1e-2 N*s/m]}\n  data:\n"
           "    - {file: s.csv, experiment: {type: dynamic}}\n")
NAFION_FREE = ("  free: {k_e: [0.1 N/m, 100 N/m], k1: [0.1 N/m, 100 N/m], k2: [0.1 N/m, 100 N/m], "
               "c1: [1e-7 N*s/m, 1e-2 N*s/m], c2: [1e-7 N*s/m, 1e-2 N*s/m]}\n")

# (id, fit file text, data files {name: text, or "fifo"}, extra arguments, the outcomes allowed)
OK, ERR, ONE = "success", "clean error", "exit 1"
CASES = [
    # 18.1 tolerances
    ("tolerance 1e-20", fit_text(extra="  tolerance: 1e-20\n"), {}, [], {ERR}),
    ("tolerance 1e-15", fit_text(extra="  tolerance: 1e-15\n"), {}, [], {OK, ONE}),
    ("tolerance nan", fit_text(extra="  tolerance: .nan\n"), {}, [], {ERR}),
    ("tolerance with a unit", fit_text(extra="  tolerance: 1e-6 s\n"), {}, [], {ERR}),
    ("tolerance 1", fit_text(extra="  tolerance: 1\n"), {}, [], {ERR}),
    # 18.2, 18.11, 18.12: sigmas and weights at the ends of double precision
    ("sigma 1e-300 nN", fit_text(), {"r.csv": sigma_csv(1e-300)}, [], {OK}),
    ("sigma 1e-320 (subnormal)", fit_text(), {"r.csv": sigma_csv(1e-320, "")}, [], {OK, ERR}),
    ("sigma 1e300 N", fit_text(), {"r.csv": sigma_csv(1e300, "N")}, [], {OK}),
    ("sigma in SI holding nN values", fit_text(), {"r.csv": sigma_csv(0.2, "")}, [], {OK}),
    ("sigma zero", fit_text(), {"r.csv": sigma_csv(0.0)}, [], {ERR}),
    ("sigma negative", fit_text(), {"r.csv": sigma_csv(-1.0)}, [], {ERR}),
    ("sigma wrong unit", fit_text(), {"r.csv": sigma_csv(0.2, "nm")}, [], {ERR}),
    ("weight 1e-12", fit_text(data=ENTRY.replace("}}", "}, weight: 1e-12}")), {}, [], {OK}),
    ("weight 1e308", fit_text(data=ENTRY.replace("}}", "}, weight: 1e308}")), {}, [], {OK}),
    ("weight 5e-324", fit_text(data=ENTRY.replace("}}", "}, weight: 5e-324}")), {}, [], {OK, ERR}),
    ("weight 1e400", fit_text(data=ENTRY.replace("}}", "}, weight: 1e400}")), {}, [], {ERR}),
    ("weight zero", fit_text(data=ENTRY.replace("}}", "}, weight: 0}")), {}, [], {ERR}),
    ("weight text", fit_text(data=ENTRY.replace("}}", "}, weight: heavy}")), {}, [], {ERR}),
    ("two files, weights 1e300 and 1e-300",
     fit_text(data=ENTRY.replace("}}", "}, weight: 1e300}") + ENTRY.replace("r.csv", "r2.csv").replace("}}", "}, weight: 1e-300}")),
     {"r2.csv": GOOD_CSV}, [], {OK}),
    # 18.3, 18.4: over-parameterised, huge standard errors, --compare keeps the others
    ("nafion all five free", fit_text(free=NAFION_FREE, top="model: nafion\n"), {}, [], {OK, ONE}),
    ("generalized maxwell, identical arms", fit_text(
        free="  free: {k_e: [0.1 N/m, 100 N/m], k1: [0.1 N/m, 100 N/m], c1: [1e-7 N*s/m, 1e-2 N*s/m], "
             "k2: [0.1 N/m, 100 N/m], c2: [1e-7 N*s/m, 1e-2 N*s/m], k3: [0.1 N/m, 100 N/m], "
             "c3: [1e-7 N*s/m, 1e-2 N*s/m]}\n", top="model: generalized_maxwell\n"), {}, [], {OK, ONE}),
    ("compare with an over-parameterised candidate", fit_text(), {}, ["--compare", "maxwell,nafion,sls,wiechert"],
     {OK, ONE}),
    ("compare with a candidate of too many parameters", fit_text(), {"r.csv": _csv(
        {"t [us]": T[:5] * 1e6, "force [nN]": _relax(T[:5]) * 1e9})}, ["--compare", "generalized_maxwell,sls"], {ONE}),
    ("compare with an unknown candidate", fit_text(), {}, ["--compare", "sls,maxwel"], {ERR}),
    ("huge bounds", fit_text(free="  free: {k: [1e-300 N/m, 1e300 N/m]}\n"), {}, [], {OK, ONE}),
    # 18.7: FIFOs and devices
    ("data file a FIFO", fit_text(), {"r.csv": "fifo"}, [], {ERR}),
    ("fit file a FIFO", None, {"f.yaml": "fifo"}, [], {ERR}),
    ("data file /dev/zero", fit_text(data=ENTRY.replace("r.csv", "/dev/zero")), {}, [], {ERR}),
    ("data file /dev/null", fit_text(data=ENTRY.replace("r.csv", "/dev/null")), {}, [], {ERR}),
    ("data file a folder", fit_text(data=ENTRY.replace("r.csv", "sub")), {"sub/x": ""}, [], {ERR}),
    ("data path with a NUL", fit_text(data=ENTRY.replace("file: r.csv", 'file: "r\\0.csv"')), {}, [], {ERR}),
    # 18.17 and other malformed cells
    ("cell 7_5", fit_text(), {"r.csv": cells("7_5")}, [], {ERR}),
    ("cell of Arabic-Indic digits", fit_text(), {"r.csv": cells("\u0667\u0665")}, [], {ERR}),
    ("cell hex", fit_text(), {"r.csv": cells("0x4b")}, [], {ERR}),
    ("cell empty", fit_text(), {"r.csv": cells("")}, [], {ERR}),
    ("cell nan", fit_text(), {"r.csv": cells("nan")}, [], {ERR}),
    ("cell -Infinity", fit_text(), {"r.csv": cells("-Infinity")}, [], {ERR}),
    ("cell 1e999", fit_text(), {"r.csv": cells("1e999")}, [], {ERR}),
    ("cell with a unit", fit_text(), {"r.csv": cells("75 nN")}, [], {ERR}),
    ("cell quoted with a newline", fit_text(), {"r.csv": cells('"7\n5"')}, [], {ERR}),
    ("force [GN] 1e308", fit_text(), {"r.csv": "t [us],force [GN]\n0,1e308\n1,2\n2,3\n3,4\n"}, [], {ERR}),
    ("t [parsec^^2]", fit_text(), {"r.csv": GOOD_CSV.replace("t [us]", "t [parsec^^2]")}, [], {ERR}),
    ("header with brackets twice", fit_text(), {"r.csv": GOOD_CSV.replace("t [us]", "t [us] [s]")}, [], {ERR}),
    ("duplicate column", fit_text(), {"r.csv": GOOD_CSV.replace("force [nN]", "t [ms]")}, [], {ERR}),
    ("ragged row", fit_text(), {"r.csv": GOOD_CSV + "1,2,3\n"}, [], {ERR}),
    ("only comments", fit_text(), {"r.csv": "# a\n# b\n\n"}, [], {ERR}),
    ("header only", fit_text(), {"r.csv": "# provenance\nt [us],force [nN]\n\n"}, [], {ERR}),
    ("comments and blank lines between rows", fit_text(), {"r.csv": GOOD_CSV.replace("\n4", "\n\n# x\n4", 3)}, [],
     {OK}),
    ("byte order mark", fit_text(), {"r.csv": "\ufeff" + GOOD_CSV}, [], {OK}),
    ("not UTF-8", fit_text(), {"r.csv": GOOD_CSV.replace("synthetic", "synth\udcb5tic")}, [], {ERR}),
    ("NUL in the data", fit_text(), {"r.csv": GOOD_CSV.replace("# synthetic", "# syn\x00thetic")}, [], {ERR}),
    ("negative time", fit_text(), {"r.csv": GOOD_CSV.replace("\n0.0,", "\n-1.0,", 1)}, [], {ERR}),
    # 18 messages: one row, data before the step
    ("one row at t = 0", fit_text(), {"r.csv": "t [us],force [nN]\n0,75\n"}, [], {ERR}),
    ("data end before the step", fit_text(data=ENTRY.replace("-5 nm}", "-5 nm, t_step: 1 ms}")), {}, [], {ERR}),
    ("two rows for three parameters", fit_text(), {"r.csv": "t [us],force [nN]\n0,75\n1,70\n"}, [], {ERR}),
    # 18.13: condition columns of AFM data (refused before any tapping run)
    ("afm: vary names a missing column", AFM_FIT.replace("VARY", ", vary: [drive_frequency]"),
     {"afm.csv": "setpoint,dissipated_energy [J]\n0.5,1e-17\n0.7,2e-17\n"}, [], {ERR}),
    ("afm: drive_frequency column of zeros", AFM_FIT.replace("VARY", ""),
     {"afm.csv": "setpoint,dissipated_energy [J],drive_frequency [Hz]\n0.5,1e-17,0\n0.7,2e-17,0\n"}, [], {ERR}),
    ("afm: a column varies the free parameter", AFM_FIT.replace("VARY", ""),
     {"afm.csv": "setpoint,dissipated_energy [J],parameters.c [N*s/m]\n0.5,1e-17,1e-6\n0.7,2e-17,1e-6\n"}, [], {ERR}),
    ("afm: no vary column", AFM_FIT.replace("VARY", ""),
     {"afm.csv": "drive_freq [Hz],dissipated_energy [J]\n75000,1e-17\n76000,2e-17\n"}, [], {ERR}),
    # 18.14: custom-law bounds
    ("custom: bounds in nm and s", fit_text(free="  free: {k: [1 nm, 20 nm], k3: [1e16 s, 1e18 s]}\n",
                                            top="model: cubic.yaml\n",
                                            data="    - {file: c.csv, experiment: {type: creep, force: -35 nN}}\n"),
     {"cubic.yaml": CUBIC, "c.csv": CREEP_CSV}, [], {ERR}),
    ("custom: k3 bound in N/m", fit_text(free="  free: {k3: [1e16 N/m, 1e18 N/m]}\n", top="model: cubic.yaml\n",
                                         data="    - {file: c.csv, experiment: {type: creep, force: -35 nN}}\n"),
     {"cubic.yaml": CUBIC, "c.csv": CREEP_CSV}, [], {ERR}),
    ("custom: right units, few evaluations",
     fit_text(free="  free: {k: [1 N/m, 20 N/m]}\n", extra="  max_evaluations: 3\n", top="model: cubic.yaml\n",
              data="    - {file: c.csv, experiment: {type: creep, force: -35 nN}}\n"),
     {"cubic.yaml": CUBIC, "c.csv": CREEP_CSV}, [], {OK, ONE}),
    # 18.18: grids
    ("spectrum at 1, 12, 23 kHz", DYN_FIT, {"s.csv": SPECTRUM}, [], {OK}),
    ("spectrum with a zero frequency", DYN_FIT, {"s.csv": SPECTRUM.replace("\n1.0,", "\n0.0,")}, [], {ERR}),
    ("non-uniform times", fit_text(), {"r.csv": _csv({"t [s]": np.geomspace(1e-9, 2e-4, 300),
                                                      "force [N]": _relax(np.geomspace(1e-9, 2e-4, 300))})}, [], {OK}),
    # the fit file's own keys
    ("bounds reversed", fit_text(free="  free: {k: [100 N/m, 0.1 N/m]}\n"), {}, [], {ERR}),
    ("bounds equal", fit_text(free="  free: {k: [1 N/m, 1 N/m]}\n"), {}, [], {ERR}),
    ("bounds infinite", fit_text(free="  free: {k: [0.1 N/m, .inf]}\n"), {}, [], {ERR}),
    ("bounds of three", fit_text(free="  free: {k: [0.1 N/m, 1 N/m, 10 N/m]}\n"), {}, [], {ERR}),
    ("bounds a mapping", fit_text(free="  free: {k: {lower: 1}}\n"), {}, [], {ERR}),
    ("start outside", fit_text(extra="  start: {k: 1000 N/m}\n"), {}, [], {ERR}),
    ("starts 0", fit_text(extra="  starts: 0\n"), {}, [], {ERR}),
    ("starts 65", fit_text(extra="  starts: 65\n"), {}, [], {ERR}),
    ("starts 64, a tiny wall-time bound", fit_text(extra="  starts: 64\n  max_wall_time: 0.05 s\n"), {}, [],
     {OK, ONE, ERR}),
    ("max_wall_time 1e400", fit_text(extra="  max_wall_time: 1e400\n"), {}, [], {ERR}),
    ("max_wall_time negative", fit_text(extra="  max_wall_time: -1 s\n"), {}, [], {ERR}),
    ("max_evaluations 1", fit_text(extra="  max_evaluations: 1\n"), {}, [], {OK, ONE}),
    ("max_evaluations 1e9", fit_text(extra="  max_evaluations: 1e9\n"), {}, [], {ERR}),
    ("fd_step 1", fit_text(extra="  fd_step: 1\n"), {}, [], {ERR}),
    ("seed negative", fit_text(extra="  seed: -1\n"), {}, [], {ERR}),
    ("analytic Jacobian of a custom law", fit_text(free="  free: {k: [1 N/m, 20 N/m]}\n", extra="  jacobian: analytic\n",
                                                   top="model: cubic.yaml\n",
                                                   data="    - {file: c.csv, experiment: {type: creep, force: -35 nN}}\n"),
     {"cubic.yaml": CUBIC, "c.csv": CREEP_CSV}, [], {ERR}),
    ("experiment tapping", fit_text(data=ENTRY.replace("type: relaxation, displacement: -5 nm", "type: tapping")), {},
     [], {ERR}),
    ("experiment times from the data", fit_text(data=ENTRY.replace("-5 nm}", "-5 nm, times: [0, 1 us]}")), {}, [],
     {ERR}),
    ("dynamic frequencies from the data", DYN_FIT.replace("type: dynamic}", "type: dynamic, frequencies: [1 kHz]}"),
     {"s.csv": SPECTRUM}, [], {ERR}),
    ("columns not an observable", fit_text(data=ENTRY.replace("{file: r.csv,", "{file: r.csv, columns: [loss],")), {},
     [], {ERR}),
    ("model a device", fit_text(top="model: /dev/zero\n"), {}, [], {ERR}),
    ("fit not a mapping", "model: sls\nfit: [1, 2]\n", {}, [], {ERR}),
    ("fit file empty", "", {}, [], {ERR}),
]


def _write(tmp_path, name, text):
    path = tmp_path / name
    path.parent.mkdir(parents=True, exist_ok=True)
    if text == "fifo":
        os.mkfifo(path)
    else:
        path.write_text(text, encoding="utf-8", errors="surrogateescape")


@pytest.mark.parametrize("text, files, extra, allowed", [pytest.param(*c[1:], id=c[0]) for c in CASES])
def test_hostile_fit_input(tmp_path, text, files, extra, allowed, request):
    _write(tmp_path, "r.csv", GOOD_CSV)
    for name, content in files.items():
        if name == "r.csv":
            (tmp_path / name).unlink()
        _write(tmp_path, name, content)
    if text is not None:
        _write(tmp_path, "f.yaml", text)
    out = tmp_path / "out"
    o = fh.run_cli(["fit", "f.yaml", "--out", out, "-q", "--workers", "1", *extra], cwd=tmp_path, seconds=120)
    kind = fh.expect(f"fit corpus: {request.node.callspec.id}", o, *sorted(allowed), strict_warnings=True,
                     mutant_text=text, reproducers=tmp_path / "fuzz-reproducers")
    if kind == ERR:
        line = o.stderr.splitlines()[-1]
        assert re.match(r"error: ([^:\s]+(:\d+)?|--compare): ", line), f"the error names no file: {line}"
    if kind in (OK, ONE) and (out / "fit.json").is_file():
        fit = json.loads((out / "fit.json").read_text())
        for name, p in fit["parameters"].items():
            assert p["standard_error"] is None or p["standard_error"] > 0, (name, p)
