"""PyPI `rainflow` and `fatpack` on the signal `vbi bench-rainflow` wrote (raw little-endian f64):
the references of that benchmark. Usage: python rainflow_peers.py FILE -> prints JSON."""
import json
import sys
import time

import fatpack
import numpy as np
import rainflow


def main():
    x = np.fromfile(sys.argv[1], dtype="<f8")
    t = time.perf_counter()
    cyc = list(rainflow.extract_cycles(x))
    t_rf = time.perf_counter() - t
    t = time.perf_counter()
    full, residue = fatpack.find_rainflow_cycles(x)
    t_fp = time.perf_counter() - t
    s3 = sum(c * r**3 for r, _, c, _, _ in cyc)
    print(json.dumps({"n": len(x), "rainflow_s": t_rf, "rainflow_cycles": sum(c for _, _, c, _, _ in cyc), "rainflow_sum_n_s3": s3,
                      "fatpack_s": t_fp, "fatpack_full_cycles": int(len(full)), "fatpack_residue_reversals": int(len(residue))}))


if __name__ == "__main__":
    main()
