"""The Ray side of `vbi bench-python --ray`: N passages (the heavy mix's trains at speeds spread
over ±10 % on the 2D beam, every one a new work item) through vbi.cluster.run on a local Ray
cluster of 1 and of 2 workers, each in a fresh cache; passages a second, and the per-task overhead:
a task's wall time beyond its passages' own (measured inside the task by the same library call)."""
import json
import sys
import tempfile
import time

import ray

import vbi
import vbi.cluster as vc

n = int(sys.argv[1])
trains = [t for t, _ in vbi.mix("heavy")]
items = [dict(kind="2d", frame=None, bound=None, train=trains[k % len(trains)],
              speed_factor=0.9 + 0.2 * k / max(n - 1, 1), model="3dof", step=1e-3) for k in range(n)]
rows = []
for workers in (1, 2):
    ray.init(num_cpus=workers, include_dashboard=False, log_to_driver=False)
    with tempfile.TemporaryDirectory() as d:
        # each worker builds its bridge once: warm it up outside the timing
        vc.run(items[:workers], d + "/warm", batch=1)
        t = time.perf_counter()
        done = vc.run(items, d + "/cache", batch=4)
        wall = time.perf_counter() - t
    ray.shutdown()
    rows.append((workers, done, wall))
# the passages' own time: the same items in a process of one thread (as a task with one CPU),
# no Ray, the bridge built before the clock starts
code = f"""
import json, sys, tempfile, time
import vbi.cluster as vc
items = json.loads(sys.stdin.read())
with tempfile.TemporaryDirectory() as d:
    vc.run_items(items[:1], d + '/warm')
    t = time.perf_counter()
    vc.run_items(items, d + '/cache')
    print((time.perf_counter() - t) / len(items))
"""
import os
import subprocess
out = subprocess.run([sys.executable, "-c", code], input=json.dumps(items[:40]), capture_output=True, text=True,
                     env={**os.environ, "RAYON_NUM_THREADS": "1"}, check=True)
own = float(out.stdout.strip().splitlines()[-1])
print(f"| Ray workers | passages | wall (s) | passages/s | speed-up |\n|---|---|---|---|---|")
base = rows[0][1] / rows[0][2]
for w, done, wall in rows:
    print(f"| {w} | {done} | {wall:.1f} | {done / wall:.2f} | {done / wall / base:.2f} |")
one = rows[0][2] / rows[0][1]
print(f"\na passage in one thread, no Ray (40 of the items): {own:.3f} s; through Ray with 1 worker: {one:.3f} s "
      f"a passage: overhead {100 * (one - own) / own:.1f} % (batches of 4)")
print(json.dumps({"rows": rows, "own_s": own}))
