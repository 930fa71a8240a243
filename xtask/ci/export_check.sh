#!/usr/bin/env bash
# `modal animate` outputs checked by the programs users open them with: the Khronos
# glTF-Validator (npm `gltf-validator`, 0 errors and 0 warnings required) and Blender (Debian's
# `blender`, headless: one animated shape key per morph target; the PC2 cache played by the Mesh
# Cache modifier). Installs both when missing. Run from the workspace root after a debug build.
set -euo pipefail
out=target/ci/export
mkdir -p "$out"
modal=target/debug/modal
[ -x "$modal" ] || cargo build -q -p modal-cli

if [ ! -d target/ci/node/node_modules/gltf-validator ]; then
    mkdir -p target/ci/node
    (cd target/ci/node && npm init -y >/dev/null && npm install --no-audit --no-fund gltf-validator@2.0.0-dev.3.10 >/dev/null)
fi
# Blender runs Debian's python3, whose glTF importer needs Debian's numpy.
if ! command -v blender >/dev/null || ! dpkg -s python3-numpy >/dev/null 2>&1; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq blender python3-numpy >/dev/null
fi

# A reduced solid (modes as targets, a tet boundary), a rod (baked line skeleton), the lamp
# (baked), and a reduced solid's PC2 with the surface modal convert writes.
"$modal" animate examples/scenes/solid_slide.json -o "$out/solid.glb" --json >"$out/solid.json"
"$modal" animate examples/scenes/solid_slide.json -o "$out/solid.pc2" --fps 30 >/dev/null
"$modal" convert examples/scenes/solid.msh "$out/solid.obj" >/dev/null
"$modal" animate examples/scenes/rod_swing.json -o "$out/rod.glb" --json >"$out/rod.json"
"$modal" animate examples/scenes/luxo_jump_heavy.json -o "$out/luxo.glb" --json >"$out/luxo.json"
# Multi-point (issue 18): blending (two pieces' targets weighted at once) and coupling.
"$modal" animate examples/scenes/walker_blend.json -o "$out/walker_blend.glb" --json >"$out/walker_blend.json"
"$modal" animate examples/scenes/walker_couple.json -o "$out/walker_couple.glb" --json >"$out/walker_couple.json"

targets() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["morph_targets"])' "$1"; }
frames() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["frames"])' "$1"; }
points=$(python3 -c 'import sys; print(sum(1 for l in open(sys.argv[1]) if l.startswith("v ")))' "$out/solid.obj")

(cd target/ci/node && node ../../../xtask/ci/gltf_validate.mjs ../export/solid.glb ../export/rod.glb ../export/luxo.glb \
    ../export/walker_blend.glb ../export/walker_couple.glb)
blender -b --factory-startup --python-exit-code 1 -P xtask/ci/blender_check.py -- \
    "$out/solid.glb:$(targets "$out/solid.json")" \
    "$out/rod.glb:$(targets "$out/rod.json")" \
    "$out/luxo.glb:$(targets "$out/luxo.json")" \
    "$out/walker_blend.glb:$(targets "$out/walker_blend.json")" \
    "$out/walker_couple.glb:$(targets "$out/walker_couple.json")" \
    "$out/solid.pc2:$out/solid.obj:$points:$(frames "$out/solid.json")" 2>&1 | grep '^blender_check'
test "${PIPESTATUS[0]}" -eq 0
