"""Render the negative Jacobi eigenfunctions of the cmc fixtures for docs/cmc.md (as thesis
figures 3.6-3.7 do).

usage: python render.py MODAL_BINARY OUT_DIR   (needs numpy and matplotlib)
For each surface: `modal gen` makes the mesh, `modal index MESH --method eigen -o M.obj --color J`
writes the J-th negative eigenfunction as vertex colours (diverging map: blue positive, white
zero, orange negative), and each triangle is drawn with the mean colour of its vertices and
Lambert shading. Writes OUT_DIR/NAME.png with one panel per eigenfunction.
"""
import json, os, subprocess, sys, tempfile
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from mpl_toolkits.mplot3d.art3d import Poly3DCollection

modal, out = sys.argv[1], sys.argv[2]
tmp = tempfile.mkdtemp()

CASES = [
    ("catenoid_a1.5", ["catenoid", "--u-min", "-1.5", "--u-max", "1.5"], (20, 30)),
    ("enneper_r1.5", ["enneper", "--r", "1.5", "--nr", "24", "--ntheta", "96"], (35, -60)),
    ("enneper_n2_r1.45", ["enneper", "--r", "1.45", "--n-power", "2", "--nr", "24", "--ntheta", "96"], (35, -60)),
    ("trinoid_rho0.2", ["trinoid", "--rho", "0.2", "--subdivisions", "4"], (60, -90)),
]


def read_obj(path):
    v, c, f = [], [], []
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            v.append([float(x) for x in t[1:4]])
            c.append([float(x) for x in t[4:7]] if len(t) >= 7 else [1, 1, 1])
        elif t[0] == "f":
            f.append([int(x.split("/")[0]) - 1 for x in t[1:4]])
    return np.array(v), np.array(c), np.array(f, dtype=int)


def panel(ax, v, c, f, title, view):
    tri = v[f]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True) + 1e-300
    light = np.array([0.3, -0.5, 0.8]); light /= np.linalg.norm(light)
    shade = 0.55 + 0.45 * np.abs(n @ light)
    col = c[f].mean(axis=1) * shade[:, None]
    ax.add_collection3d(Poly3DCollection(tri, facecolors=np.clip(col, 0, 1), edgecolors="none"))
    lo, hi = v.min(axis=0), v.max(axis=0)
    mid, r = (lo + hi) / 2, (hi - lo).max() / 2
    ax.set_xlim(mid[0] - r, mid[0] + r); ax.set_ylim(mid[1] - r, mid[1] + r); ax.set_zlim(mid[2] - r, mid[2] + r)
    ax.view_init(*view); ax.set_axis_off(); ax.set_title(title, fontsize=9)


os.makedirs(out, exist_ok=True)
for name, gen, view in CASES:
    mesh = os.path.join(tmp, name + ".ply")
    subprocess.run([modal, "gen", *gen, "-o", mesh], check=True)
    j = json.loads(subprocess.run([modal, "index", mesh, "--method", "eigen", "--json"],
                                  check=True, capture_output=True, text=True).stdout)
    neg = j["negative_eigenvalues"]
    fig = plt.figure(figsize=(3.2 * max(1, len(neg)), 3.4))
    for k, lam in enumerate(neg):
        obj = os.path.join(tmp, f"{name}_{k}.obj")
        subprocess.run([modal, "index", mesh, "--method", "eigen", "-o", obj, "--color", str(k)],
                       check=True, capture_output=True)
        v, c, f = read_obj(obj)
        ax = fig.add_subplot(1, len(neg), k + 1, projection="3d")
        panel(ax, v, c, f, f"λ{k + 1} = {lam:.4f}", view)
    fig.suptitle(f"{name}: index {j['index']}", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, name + ".png"), dpi=110)
    plt.close(fig)
    print(name, "index", j["index"], neg)
