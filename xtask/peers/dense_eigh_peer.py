"""Peer: the thesis's method for the index, a dense LAPACK full spectrum (scipy.linalg.eigh,
eigenvalues only) of K phi = lam M phi, on matrices written by us.

usage: python dense_eigh_peer.py K.mtx M.mtx [--eps EPS] [--repeat R]
Prints one JSON object: seconds (best of R, the eigh call only), n, index (count of lam < -eps),
nullity (count of |lam| <= eps), lowest (the 5 lowest eigenvalues).
"""
import argparse, json, time
import numpy as np, scipy.io as sio, scipy.linalg as sl

p = argparse.ArgumentParser()
p.add_argument("K"); p.add_argument("M")
p.add_argument("--eps", type=float, default=0.0)
p.add_argument("--repeat", type=int, default=1)
a = p.parse_args()
K = sio.mmread(a.K).toarray(); M = sio.mmread(a.M).toarray()
best = None
for _ in range(a.repeat):
    t = time.perf_counter()
    lam = sl.eigh(K, M, eigvals_only=True)
    dt = time.perf_counter() - t
    best = dt if best is None else min(best, dt)
print(json.dumps({"peer": "scipy.linalg.eigh (LAPACK, eigenvalues only)", "seconds": best,
                  "n": int(K.shape[0]), "index": int(np.sum(lam < -a.eps)),
                  "nullity": int(np.sum(np.abs(lam) <= a.eps)), "lowest": lam[:5].tolist()}))
