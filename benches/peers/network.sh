#!/usr/bin/env bash
# The network solve beside scipy's cg and spsolve, in one run on the same assembled system.
#
#   bash benches/peers/network.sh [K] [frictional] [no-spsolve]
#
# K: the fixture tiled KxKxK (default 2: 16 000 spheres). Installs numpy and scipy into
# benches/peers/.venv (git-ignored), builds the release example `network_export`, which times
# granmod's matrix-free CG (1e-6) and writes the system to a temporary directory (deleted at
# the end), then times scipy on it.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
k="${1:-2}"
venv="${PEERS_VENV:-$here/.venv}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -c "import numpy, scipy" 2>/dev/null ||
    "$venv/bin/pip" install --quiet numpy scipy
cd "$root"
cargo build --quiet --release --example network_export
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
target/release/examples/network_export "$k" "$tmp" "${2:-frictionless}"
"$venv/bin/python" "$here/network.py" "$tmp" "${3:-}"
