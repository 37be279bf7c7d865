#!/usr/bin/env bash
# granmod beside scipy's cKDTree, freud and numpy, in one run on the same dump.
#
#   bash benches/peers/run.sh [K]     # the frictional fixture tiled KxKxK (default 4: 128 000 spheres)
#
# Installs numpy, scipy and freud-analysis into benches/peers/.venv (git-ignored), builds the
# release example `large_pipeline`, writes the tiled dump to a temporary directory (deleted at
# the end), and prints each peer's time over granmod's for the same stage.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
k="${1:-4}"
venv="$here/.venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -c "import numpy, scipy, freud" 2>/dev/null ||
    "$venv/bin/pip" install --quiet numpy scipy freud-analysis
cd "$root"
cargo build --quiet --release --bin granmod --example large_pipeline
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
target/release/granmod tile fixtures/lmp_hooke_history/packing.dump.gz --reps "${k}x${k}x${k}" -o "$tmp/packing.dump"
"$venv/bin/python" - <<'PY'
import numpy, scipy, freud
print(f"numpy {numpy.__version__}, scipy {scipy.__version__}, freud {freud.__version__}")
PY
"$venv/bin/python" "$here/peers.py" "$tmp/packing.dump" target/release/examples/large_pipeline
