"""scipy's differential_evolution on the objective of `vbi bench-update`, evaluated by the Rust
binary through a pipe (`vbi objective`): the same objective, evaluations counted until the value to
reach. Usage: python scipy_de.py VBI TARGET SEEDS lo:hi [lo:hi ...] -> prints JSON (median run)."""
import json
import subprocess
import sys
import time

from scipy.optimize import differential_evolution


class Stop(Exception):
    pass


def main():
    vbi, target, seeds = sys.argv[1], float(sys.argv[2]), int(sys.argv[3])
    bounds = [tuple(float(v) for v in b.split(":")) for b in sys.argv[4:]]
    proc = subprocess.Popen([vbi, "objective"], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, bufsize=1)
    runs = []
    for seed in range(1, seeds + 1):
        count = [0]
        best = [float("inf")]

        def f(x):
            proc.stdin.write(" ".join(repr(float(v)) for v in x) + "\n")
            v = float(proc.stdout.readline())
            count[0] += 1
            best[0] = min(best[0], v)
            return v

        def cb(xk, convergence=None):
            if best[0] <= target:
                raise Stop()

        t0 = time.perf_counter()
        try:
            differential_evolution(f, bounds, polish=False, seed=seed, tol=0, atol=0, maxiter=2000, callback=cb)
        except Stop:
            pass
        runs.append((count[0], time.perf_counter() - t0, best[0]))
    proc.stdin.close()
    proc.wait()
    runs.sort()
    n, w, v = runs[len(runs) // 2]
    print(json.dumps({"evaluations": n, "wall_s": w, "value": v}))


if __name__ == "__main__":
    main()
