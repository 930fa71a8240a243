"""Render the patch layouts of the validation fixtures for docs/patchlayout.md.

usage: python render.py MODAL_BINARY OUT_DIR   (needs numpy and matplotlib)
For each fixture: makes the mesh (modal gen, or the committed gmsh files), runs
`modal layout MESH --json --curves C.obj`, and draws the triangles coloured by patch kind and id
(faces blue, fillets orange, nodes green) with Lambert shading, the feature curves in black and
the node curves in red, from two opposite viewpoints. Writes OUT_DIR/NAME.png.
"""
import json, os, subprocess, sys, tempfile
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
from mpl_toolkits.mplot3d.art3d import Poly3DCollection, Line3DCollection

modal, out = sys.argv[1], sys.argv[2]
root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
tmp = tempfile.mkdtemp()


def read_obj(path):
    v, f, lines, groups, g = [], [], [], [], None
    for line in open(path):
        t = line.split()
        if not t:
            continue
        if t[0] == "v":
            v.append([float(x) for x in t[1:4]])
        elif t[0] == "f":
            f.append([int(x.split("/")[0]) - 1 for x in t[1:4]])
        elif t[0] == "g":
            g = t[1]
        elif t[0] == "l":
            lines.append([int(x) - 1 for x in t[1:]])
            groups.append(g)
    return np.array(v), np.array(f, dtype=int), lines, groups


BASE = {"face": (0.26, 0.52, 0.96), "fillet": (0.96, 0.59, 0.16), "node": (0.24, 0.71, 0.29)}


def render(name, mesh, extra=()):
    js = os.path.join(tmp, name + ".json")
    curves = os.path.join(tmp, name + "_curves.obj")
    res = subprocess.run([modal, "layout", mesh, "--json", "--curves", curves, *extra],
                         check=True, capture_output=True, text=True)
    layout = json.loads(res.stdout)
    V, F, _, _ = read_obj(mesh)
    CV, _, lines, groups = read_obj(curves)
    P = V[F]
    n = np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0])
    n /= np.linalg.norm(n, axis=1)[:, None]
    light = np.array([0.3, -0.5, 0.8]); light /= np.linalg.norm(light)
    shade = 0.45 + 0.55 * np.abs(n @ light)
    shades = np.array([0.62, 0.85, 1.0, 0.74, 0.93, 0.68])
    col = np.array([BASE[l] for l in layout["labels"]]) * shades[np.array(layout["patch"]) % 6][:, None]
    col = np.clip(col * shade[:, None], 0, 1)
    c = layout["counts"]
    fig = plt.figure(figsize=(10, 4.6))
    for k, (elev, azim) in enumerate([(28, -58), (-28, 122)]):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        ax.computed_zorder = False
        e, a = np.radians(elev), np.radians(azim)
        view = np.array([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)])
        front = n @ view > 0  # back-face culling: matplotlib's painter sort is unreliable
        ax.add_collection3d(Poly3DCollection(P[front], facecolors=col[front],
                                             edgecolors=col[front], linewidths=0.3, zorder=1))
        for kind, colour, width in [("feature", "black", 1.4), ("node", "red", 1.2), ("offset", "white", 0.9)]:
            # Keep the curve segments whose points lie on the visible side of the part.
            segs = []
            for l, g in zip(lines, groups):
                if g.startswith(kind):
                    pts = CV[l]
                    keep = (pts - V.mean(0)) @ view > -0.05 * np.ptp(V, 0).max()
                    segs += [pts[i:i + 2] for i in range(len(pts) - 1) if keep[i] and keep[i + 1]]
            ax.add_collection3d(Line3DCollection(segs, colors=colour, linewidths=width, zorder=2))
        lo, hi = V.min(0), V.max(0)
        mid, span = (lo + hi) / 2, (hi - lo).max() / 2
        ax.set_xlim(mid[0] - span, mid[0] + span); ax.set_ylim(mid[1] - span, mid[1] + span)
        ax.set_zlim(mid[2] - span, mid[2] + span)
        ax.view_init(elev, azim); ax.set_axis_off()
        try:
            ax.set_box_aspect((1, 1, 1))
        except AttributeError:
            pass
        ax.set_proj_type("ortho")
    fig.suptitle(f"{name}: {len(F)} triangles, {c['face']} face / {c['fillet']} fillet / "
                 f"{c['node']} node patches (black: smoothed feature edges, white: offset curves, red: node curves)",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(os.path.join(out, name + ".png"), dpi=90)
    plt.close(fig)
    print(name, c)


def gen(name, *args):
    path = os.path.join(tmp, name + ".obj")
    subprocess.run([modal, "gen", "rounded-box", *args, "-o", path], check=True)
    return path


os.makedirs(out, exist_ok=True)
render("rounded_box", gen("rounded_box"))
render("unequal_box", gen("unequal_box", "--size", "3,2,1", "--radius", "0.25",
                          "--segments", "6", "--resolution", "6"))
# Noisy: the default box with every coordinate jittered by up to 0.002 (1 % of r), as the fixture.
V, F, _, _ = read_obj(gen("noisy_src"))
rng = np.random.default_rng(1)
V = V + rng.uniform(-0.002, 0.002, V.shape)
noisy = os.path.join(tmp, "noisy_box.obj")
with open(noisy, "w") as f:
    f.writelines(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in V)
    f.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F)
render("noisy_box", noisy)
for name in ["gmsh_box", "gmsh_lpart", "gmsh_mixed"]:
    render(name, os.path.join(root, "fixtures", "patchlayout", name + ".obj"))
