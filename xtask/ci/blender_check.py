"""Import `modal animate` outputs into Blender (headless) and check what a user would see.

Run: blender -b --factory-startup --python-exit-code 1 -P blender_check.py -- SPEC [SPEC ...]
where SPEC is FILE.glb:TARGETS (a glTF whose mesh must come in with TARGETS animated shape keys
besides the basis) or FILE.pc2:MESH.obj:POINTS:FRAMES (a point cache that Blender's Mesh Cache
modifier must play on MESH.obj, with POINTS points and FRAMES samples). Prints one line per file
and exits 1 on the first mismatch.
"""
import sys

import bpy
import numpy

# Debian's Blender 3.4 glTF importer still uses `numpy.bool`, which numpy 1.24 (Debian 12's)
# removed; give it the builtin it aliased.
if not hasattr(numpy, "bool"):
    numpy.bool = bool


def fail(msg):
    print("blender_check: FAIL:", msg)
    sys.exit(1)


def clear():
    bpy.ops.wm.read_factory_settings(use_empty=True)


def check_glb(path, targets):
    clear()
    bpy.ops.import_scene.gltf(filepath=path)
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    if len(meshes) != 1:
        fail(f"{path}: {len(meshes)} mesh objects")
    obj = meshes[0]
    keys = obj.data.shape_keys
    blocks = [] if keys is None else list(keys.key_blocks)
    if len(blocks) != targets + 1:
        fail(f"{path}: {len(blocks)} shape keys, expected {targets} + basis")
    action = keys.animation_data.action if keys and keys.animation_data else None
    if action is None:
        fail(f"{path}: the shape keys have no action")
    animated = {fc.data_path for fc in action.fcurves}
    missing = [b.name for b in blocks[1:] if f'key_blocks["{b.name}"].value' not in animated]
    if missing:
        fail(f"{path}: shape keys without an animation curve: {missing[:5]}")
    print(f"blender_check: {path}: {len(blocks) - 1} animated shape keys, action {action.name!r}")


def check_pc2(path, mesh, points, frames):
    clear()
    bpy.ops.wm.obj_import(filepath=mesh)
    obj = [o for o in bpy.context.scene.objects if o.type == "MESH"][0]
    mod = obj.modifiers.new("cache", "MESH_CACHE")
    mod.cache_format = "PC2"
    mod.filepath = path
    # Frame 1 and a later frame must move the vertices differently (the cache is read).
    deps = bpy.context.evaluated_depsgraph_get()
    shapes = []
    for f in (1, max(1, frames // 2)):
        bpy.context.scene.frame_set(f)
        ev = obj.evaluated_get(deps)
        shapes.append([tuple(v.co) for v in ev.data.vertices])
    if len(shapes[0]) != points:
        fail(f"{path}: {len(shapes[0])} vertices, expected {points}")
    if shapes[0] == shapes[1]:
        fail(f"{path}: frames 1 and {frames // 2} are equal: the cache did not play")
    print(f"blender_check: {path}: Mesh Cache plays {points} points")


args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
for spec in args:
    parts = spec.split(":")
    if parts[0].endswith(".glb"):
        check_glb(parts[0], int(parts[1]))
    elif parts[0].endswith(".pc2"):
        check_pc2(parts[0], parts[1], int(parts[2]), int(parts[3]))
    else:
        fail(f"unknown spec {spec}")
print("blender_check: all passed")
