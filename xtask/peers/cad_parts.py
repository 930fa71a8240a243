"""CAD parts with sharp edges for the feature-distance benchmark (issue 20, item 5).

usage: cad_parts.py OUT_DIR

Builds with gmsh's OpenCASCADE kernel, meshes (frontal-Delaunay, a size field that varies
across the part so the sampling is not uniform) and writes, for every part NAME:

- OUT_DIR/NAME.obj: the surface triangle mesh (vertices welded, 0-based order kept);
- OUT_DIR/NAME.json: {"vertices", "triangles", "crease": [vertex indices on B-rep edges whose two
  faces' normals differ by more than 40 degrees at the edge's middle], "corners": [vertices on
  B-rep corners], "edges": number of crease B-rep edges}.

The B-rep edges are the ground truth: a mesh vertex is a crease vertex when gmsh placed it on a
model curve (dimension 1) that separates two different faces (seams of periodic faces such as a
cylinder's are left out). Prints one JSON object: the parts written.
"""

import json
import math
import os
import sys

import gmsh


def box(occ):
    occ.addBox(0, 0, 0, 1.0, 0.62, 0.41)


def l_bracket(occ):
    # Two flanges: a base plate and an upright, fused (one concave edge between them).
    a = occ.addBox(0, 0, 0, 1.0, 0.7, 0.12)
    b = occ.addBox(0, 0, 0, 0.14, 0.7, 0.8)
    occ.fuse([(3, a)], [(3, b)])


def bracket_with_holes(occ):
    # The L-bracket with a through-hole in each flange and a notch cut from the base's corner.
    a = occ.addBox(0, 0, 0, 1.0, 0.7, 0.12)
    b = occ.addBox(0, 0, 0, 0.14, 0.7, 0.8)
    fused, _ = occ.fuse([(3, a)], [(3, b)])
    h1 = occ.addCylinder(0.62, 0.35, -0.1, 0, 0, 0.4, 0.13)
    h2 = occ.addCylinder(-0.1, 0.35, 0.5, 0.4, 0, 0, 0.1)
    notch = occ.addBox(0.8, 0.55, -0.1, 0.3, 0.3, 0.4)
    occ.cut(fused, [(3, h1), (3, h2), (3, notch)])


def stepped_block(occ):
    # A block with a step and a slot: convex and concave edges of several lengths.
    a = occ.addBox(0, 0, 0, 1.2, 0.5, 0.3)
    b = occ.addBox(0, 0, 0.3, 0.6, 0.5, 0.25)
    fused, _ = occ.fuse([(3, a)], [(3, b)])
    slot = occ.addBox(0.75, -0.1, 0.18, 0.2, 0.7, 0.2)
    occ.cut(fused, [(3, slot)])


PARTS = {
    "box": (box, 0.026),
    "l_bracket": (l_bracket, 0.024),
    "bracket_holes": (bracket_with_holes, 0.022),
    "stepped_block": (stepped_block, 0.02),
}


def mesh_part(name, build, h, out):
    gmsh.clear()
    gmsh.model.add(name)
    build(gmsh.model.occ)
    gmsh.model.occ.synchronize()
    # Non-uniform sampling: the element size varies by a factor of about 2 across the part.
    f = gmsh.model.mesh.field.add("MathEval")
    gmsh.model.mesh.field.setString(f, "F", f"{h} * (0.7 + 0.6 * (0.5 + 0.5 * sin(5.1 * x + 3.7 * y + 2.3 * z)))")
    gmsh.model.mesh.field.setAsBackgroundMesh(f)
    gmsh.option.setNumber("Mesh.MeshSizeExtendFromBoundary", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromPoints", 0)
    gmsh.option.setNumber("Mesh.MeshSizeFromCurvature", 0)
    gmsh.option.setNumber("Mesh.Algorithm", 6)  # frontal-Delaunay
    gmsh.option.setNumber("Mesh.RandomSeed", 7)
    gmsh.model.mesh.generate(2)

    tags, coords, _ = gmsh.model.mesh.getNodes()
    index = {int(t): i for i, t in enumerate(tags)}
    xyz = [coords[3 * i : 3 * i + 3] for i in range(len(tags))]
    tris = []
    for dim, stag in gmsh.model.getEntities(2):
        types, _, nodes = gmsh.model.mesh.getElements(2, stag)
        for t, ns in zip(types, nodes):
            if t != 2:
                continue
            for k in range(0, len(ns), 3):
                tris.append([index[int(ns[k])], index[int(ns[k + 1])], index[int(ns[k + 2])]])

    crease = set()
    edges = 0
    for dim, ctag in gmsh.model.getEntities(1):
        up, _ = gmsh.model.getAdjacencies(1, ctag)
        faces = sorted(set(up))
        if len(faces) != 2:
            continue  # a seam of one periodic face, not a feature edge
        if dihedral_degrees(ctag, faces) <= 40.0:
            continue  # a split line between two faces that meet smoothly (none in these parts)
        edges += 1
        ntags, _, _ = gmsh.model.mesh.getNodes(1, ctag, includeBoundary=True)
        crease.update(index[int(t)] for t in ntags)
    corners = set()
    for dim, ptag in gmsh.model.getEntities(0):
        ntags, _, _ = gmsh.model.mesh.getNodes(0, ptag)
        corners.update(index[int(t)] for t in ntags)

    orient(tris, xyz)
    with open(os.path.join(out, name + ".obj"), "w") as fh:
        for p in xyz:
            fh.write(f"v {p[0]:.17g} {p[1]:.17g} {p[2]:.17g}\n")
        for t in tris:
            fh.write(f"f {t[0] + 1} {t[1] + 1} {t[2] + 1}\n")
    with open(os.path.join(out, name + ".json"), "w") as fh:
        json.dump(
            {
                "vertices": len(xyz),
                "triangles": len(tris),
                "crease": sorted(crease),
                "corners": sorted(corners),
                "edges": edges,
            },
            fh,
        )
    return {"name": name, "vertices": len(xyz), "triangles": len(tris), "crease": len(crease), "edges": edges}


def dihedral_degrees(curve, faces):
    """The angle between the two faces' normals at the middle of the curve, 0 to 90 degrees
    (OpenCASCADE orients faces by their own parametrisation, so the sign is not used)."""
    lo, hi = gmsh.model.getParametrizationBounds(1, curve)
    xyz = gmsh.model.getValue(1, curve, [0.5 * (lo[0] + hi[0])])
    normals = []
    for f in faces:
        uv = gmsh.model.getParametrization(2, f, xyz)
        normals.append(gmsh.model.getNormal(f, uv))
    c = abs(sum(a * b for a, b in zip(normals[0], normals[1])))
    return math.degrees(math.acos(min(1.0, c)))


def orient(tris, xyz):
    """Make the orientation consistent across faces (breadth-first over shared edges), then
    outward (positive signed volume)."""
    from collections import defaultdict, deque

    by_edge = defaultdict(list)
    for i, t in enumerate(tris):
        for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            by_edge[(min(a, b), max(a, b))].append(i)
    seen = [False] * len(tris)
    for s in range(len(tris)):
        if seen[s]:
            continue
        seen[s] = True
        q = deque([s])
        while q:
            i = q.popleft()
            t = tris[i]
            for a, b in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
                for j in by_edge[(min(a, b), max(a, b))]:
                    if seen[j]:
                        continue
                    u = tris[j]
                    # Consistent when the neighbour runs the shared edge the other way (b → a).
                    same = any((u[k], u[(k + 1) % 3]) == (a, b) for k in range(3))
                    if same:
                        u[1], u[2] = u[2], u[1]
                    seen[j] = True
                    q.append(j)
    vol = 0.0
    for t in tris:
        a, b, c = (xyz[v] for v in t)
        vol += (
            a[0] * (b[1] * c[2] - b[2] * c[1])
            - a[1] * (b[0] * c[2] - b[2] * c[0])
            + a[2] * (b[0] * c[1] - b[1] * c[0])
        )
    if vol < 0:
        for t in tris:
            t[1], t[2] = t[2], t[1]


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    gmsh.initialize()
    gmsh.option.setNumber("General.Terminal", 0)
    parts = [mesh_part(name, build, h, out) for name, (build, h) in PARTS.items()]
    gmsh.finalize()
    print(json.dumps({"gmsh": gmsh.__version__, "parts": parts}))


if __name__ == "__main__":
    main()
