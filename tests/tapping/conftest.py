"""pytest hooks for the tapping tests: print the recorded (not asserted) quantities and run times."""
import json

import tapping_helpers as th


def pytest_terminal_summary(terminalreporter):
    tr = terminalreporter
    if th.REPORT:
        tr.section("tapping: recorded quantities (not asserted)")
        for line in th.REPORT:
            tr.write_line(line)
    if th._TIMES:
        tr.section("tapping: wall time per distinct run (slowest first)")
        for (model, _s, exp), dt in sorted(th._TIMES.items(), key=lambda kv: -kv[1])[:30]:
            e = json.loads(exp)
            what = {k: e[k] for k in ("type", "z_c", "samples_per_period") if k in e}
            if "cantilever" in e:
                what["Q"] = e["cantilever"].get("Q")
            if (e.get("tip") or {}).get("hamaker") in (0, "0"):
                what["hamaker"] = 0
            if "solver" in e or "steady" in e:
                what.update({k: e[k] for k in ("solver", "steady") if k in e})
            if e.get("type") == "sweep":
                what["vary"] = e.get("vary")
            tr.write_line(f"{dt:7.2f} s  {model}  {what}")
