"""libcosim (libcosimpy) running an .ssp with its fixed-step algorithm, for `vbi bench`: the same
FMUs as the Rust master, weak (Jacobi, non-iterative) coupling as libcosim does it.
Usage: python libcosim_run.py SYSTEM.ssp STEP END → prints JSON (wall time of simulate_until,
steps, whether the run diverged: a step failed, or a non-finite or runaway midspan displacement)."""
import json
import math
import sys
import time

from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy._internal import get_last_error_message

NS = 1_000_000_000


def main():
    ssp, step, end = sys.argv[1], float(sys.argv[2]), float(sys.argv[3])
    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(ssp, step_size=int(round(step * NS)))
    index = {s.name.decode(): s.index for s in ex.slave_infos()}
    b = index["bridge"]
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(b) if v.type == CosimVariableType.REAL.value}["midspan.w"]
    obs = CosimObserver.create_last_value()
    ex.add_observer(obs)
    n = int(round(end / step))
    # step in blocks so that a diverging run is seen as it happens
    block = max(1, n // 100)
    done, wmax, ok, msg = 0, 0.0, True, ""
    t0 = time.perf_counter()
    while done < n:
        k = min(block, n - done)
        if not ex.step(k):
            ok, msg = False, get_last_error_message()
            break
        done += k
        w = obs.last_real_values(b, [vr])[0]
        if not math.isfinite(w):
            ok, msg = False, f"midspan.w = {w}"
            break
        wmax = max(wmax, abs(w))
    wall = time.perf_counter() - t0
    diverged = (not ok) or wmax > 1.0  # a 59.4 m railway span does not deflect a metre
    print(json.dumps({"steps": done, "wall_s": wall, "max_abs_midspan_w": wmax, "diverged": diverged, "error": msg}))


if __name__ == "__main__":
    main()
