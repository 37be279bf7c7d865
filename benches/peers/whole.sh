#!/usr/bin/env bash
# The whole process at 10^6 spheres: granmod `analyze` beside OVITO's Python module (read +
# bonds), scipy's cKDTree and freud (contact step alone), in one run on the same dump.
#
#   bash benches/peers/whole.sh [DUMP] [BASELINE_GRANMOD]
#
# Without DUMP, the frictional fixture is tiled 8x8x8 (1 024 000 spheres) and written with the
# columns `id type x y z radius` (69 MB) to a temporary directory, deleted at the end. The
# venv is $PEERS_VENV (default benches/peers/.venv, git-ignored), with numpy, scipy,
# freud-analysis and ovito installed into it. BASELINE_GRANMOD is an older granmod binary
# timed beside the current one (before/after).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${PEERS_VENV:-$here/.venv}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -c "import numpy, scipy, freud, ovito" 2>/dev/null ||
    "$venv/bin/pip" install --quiet numpy scipy freud-analysis ovito
cd "$root"
cargo build --quiet --release --bin granmod
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
dump="${1:-}"
if [ -z "$dump" ]; then
    target/release/granmod tile fixtures/lmp_hooke_history/packing.dump.gz --reps 8x8x8 -o "$tmp/full.dump"
    awk 'NR<=8{print;next} NR==9{print "ITEM: ATOMS id type x y z radius";next} {print $1,$2,$3,$4,$5,$6}' \
        "$tmp/full.dump" > "$tmp/packing.dump"
    rm "$tmp/full.dump"
    dump="$tmp/packing.dump"
fi
"$venv/bin/python" - <<'PY'
import numpy, scipy, freud, ovito
print(f"numpy {numpy.__version__}, scipy {scipy.__version__}, freud {freud.__version__}, ovito {'.'.join(map(str, ovito.version))}")
PY
cd "$here"
"$venv/bin/python" whole.py "$dump" "$root/target/release/granmod" ${2:+"$2"}
