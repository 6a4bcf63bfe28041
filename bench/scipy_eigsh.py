"""scipy's eigsh in shift-invert mode (ARPACK + SuperLU of K - sigma*M) on Matrix Market files
written by `vbi frame --matrix-market DIR`: the reference for `vbi bench-eigen`.
Usage: python scipy_eigsh.py DIR N_MODES SIGMA -> prints JSON (seconds, peak RSS, frequencies)."""
import json
import resource
import sys
import time

import numpy as np
import scipy.io
from scipy.sparse.linalg import eigsh


def main():
    d, k, sigma = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
    K = scipy.io.mmread(f"{d}/K.mtx").tocsc()
    M = scipy.io.mmread(f"{d}/M.mtx").tocsc()
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    t = time.perf_counter()
    w, _ = eigsh(K, k=k, M=M, sigma=sigma, which="LM", tol=1e-12)
    secs = time.perf_counter() - t
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    f = np.sqrt(np.maximum(np.sort(w), 0.0)) / (2 * np.pi)
    print(json.dumps({"seconds": secs, "peak_rss_kib": rss, "rss_before_kib": rss0, "frequencies_hz": f.tolist(), "n": K.shape[0]}))


if __name__ == "__main__":
    main()
