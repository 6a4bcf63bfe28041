"""The Python side of `vbi bench-python`: the median time of N passages of EC1 type 5 (3-DOF
cars) on the 2D beam through vbi.Bridge.passage (the FMU written once, as on the Rust side)."""
import json
import statistics
import sys
import tempfile
import time

import vbi

n = int(sys.argv[1])
with tempfile.TemporaryDirectory() as d:
    b = vbi.Bridge("2d", workdir=d)
    b.passage("ec1-1")  # writes the bridge FMU, as the Rust side does before timing
    times = []
    for _ in range(n):
        t = time.perf_counter()
        b.passage("ec1-5")
        times.append(time.perf_counter() - t)
print(json.dumps({"median_s": statistics.median(times)}))
