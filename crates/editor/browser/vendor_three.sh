#!/usr/bin/env bash
# Vendor three.js into crates/editor/web/three/ (the editor embeds these files in the binary):
#   bash crates/editor/browser/vendor_three.sh 0.187.0
# Fetches the npm package with `npm pack` into a temporary folder, copies build/three.module.js,
# build/three.core.js, examples/jsm/controls/OrbitControls.js and LICENSE unmodified, and checks
# that the module still imports './three.core.js' and OrbitControls still imports 'three' (the
# page's import map). Then rebuild and run crates/editor/browser/check.sh.
set -euo pipefail
version="${1:?usage: vendor_three.sh VERSION (e.g. 0.187.0)}"
cd "$(dirname "$0")/../../.."
dest=crates/editor/web/three
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(cd "$tmp" && npm pack --silent "three@$version" >/dev/null && tar xzf "three-$version.tgz")
pkg="$tmp/package"
cp "$pkg/build/three.module.js" "$pkg/build/three.core.js" "$dest/"
cp "$pkg/examples/jsm/controls/OrbitControls.js" "$dest/"
cp "$pkg/LICENSE" "$dest/LICENSE"
grep -q "from './three.core.js'" "$dest/three.module.js" || { echo "three.module.js no longer imports ./three.core.js" >&2; exit 1; }
grep -q "from 'three'" "$dest/OrbitControls.js" || { echo "OrbitControls.js no longer imports 'three'" >&2; exit 1; }
sed -i "s/package \`three\` [0-9.]*, unmodified/package \`three\` $version, unmodified/" "$dest/README.md"
echo "vendored three $version into $dest"
