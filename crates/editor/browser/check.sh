#!/usr/bin/env bash
# The `modal serve` page tested in a real browser (crates/editor/browser/editor.test.mjs):
# Debian's Chromium headless with software WebGL (SwiftShader), driven from node by
# playwright-core. What CI runs, from the workspace root, after a debug build:
#
#   bash crates/editor/browser/check.sh
#
# Installs what is missing:
# - Debian's `chromium` (/usr/bin/chromium) with apt-get;
# - playwright-core, with `npm ci` from this folder's package.json and package-lock.json, into
#   $TARGET/ci/browser/node_modules (TARGET = $CARGO_TARGET_DIR or ./target: ignored by git,
#   nothing installed in the source tree); harness.mjs loads it from there;
# - the binary: `cargo build -q -p modal-cli` only if $TARGET/debug/modal is missing.
# MODAL_BIN=PATH tests another binary (e.g. MODAL_BIN=/path/to/debug/modal); with
# MODAL_EDITOR_WEB_DIR=crates/editor/web the server reads the page from the source tree
# instead of the binary (for work on the page without a rebuild).
set -euo pipefail
cd "$(dirname "$0")/../../.."
here=crates/editor/browser
target="${CARGO_TARGET_DIR:-target}"
start=$(date +%s)

if [ -z "${CHROMIUM:-}" ] && [ ! -x /usr/bin/chromium ]; then
    echo "check.sh: installing Debian's chromium"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq chromium >/dev/null
fi

modules="$target/ci/browser"
if [ ! -f "$modules/node_modules/playwright-core/package.json" ] \
    || ! cmp -s "$here/package-lock.json" "$modules/package-lock.json"; then
    echo "check.sh: installing playwright-core into $modules"
    mkdir -p "$modules"
    cp "$here/package.json" "$here/package-lock.json" "$modules/"
    (cd "$modules" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
MODAL_BROWSER_MODULES="$(cd "$modules" && pwd)"
export MODAL_BROWSER_MODULES

if [ -z "${MODAL_BIN:-}" ]; then
    MODAL_BIN="$(pwd)/$target/debug/modal"
    [ -x "$MODAL_BIN" ] || cargo build -q -p modal-cli
fi
export MODAL_BIN

echo "check.sh: $(/usr/bin/chromium --version 2>/dev/null || echo "${CHROMIUM:-chromium}"), node $(node --version), $MODAL_BIN"
node --test "$here/editor.test.mjs"
echo "check.sh: $(($(date +%s) - start)) s"
