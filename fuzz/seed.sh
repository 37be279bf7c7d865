#!/usr/bin/env bash
# Build the seed corpora of the fuzz targets from the repository's own files: small slices of
# the fixtures (header + first rows, the count rewritten to match), a gzip copy of one slice,
# and every bad and odd input the tests read. Run from fuzz/; corpus/ is not committed.
# Adding a target: give it a corpus/NAME/ here.
set -euo pipefail
cd "$(dirname "$0")"
root=..
mkdir -p corpus/dump corpus/contacts corpus/scene corpus/binary corpus/vtk corpus/zstd

# slice FILE ROWS OUT: the first frame's header with its count set to ROWS, then ROWS rows.
slice() {
    local file=$1 rows=$2 out=$3
    { if [[ $file == *.gz ]]; then zcat "$file"; else cat "$file"; fi; } | awk -v n="$rows" '
        /^ITEM: (ATOMS|ENTRIES)/ { print; inrows = 1; next }
        prev_count { print n; prev_count = 0; next }
        /^ITEM: NUMBER OF/ { print; prev_count = 1; next }
        inrows { if (k++ < n) print; else exit; next }
        { print }' >"$out" || true # awk stops early: the reader's broken pipe is expected
}

for d in "$root"/fixtures/*/; do
    name=$(basename "$d")
    for f in "$d"packing.dump* "$d"trajectory.dump*; do
        [[ -e $f ]] || continue
        base=$(basename "$f")
        slice "$f" 6 "corpus/dump/$name-${base%%.*}.dump"
    done
    for f in "$d"contacts.dump*; do
        [[ -e $f ]] || continue
        slice "$f" 6 "corpus/contacts/$name.local"
    done
done
gzip -c corpus/dump/lmp_hooke_history-packing.dump >corpus/dump/gzip-slice.dump.gz
gzip -c corpus/contacts/lmp_hooke_history.local >corpus/contacts/gzip-slice.local.gz

for f in "$root"/tests/bad_inputs/* "$root"/tests/odd_inputs/* "$root"/tests/fuzz_regressions/*; do
    [[ -e $f ]] || continue
    case $f in
        *.md) ;;
        *.local) cp "$f" corpus/contacts/ ;;
        *.toml) cp "$f" corpus/scene/ ;;
        *) cp "$f" corpus/dump/ ;;
    esac
done
cp "$root"/examples/scenes/*.toml corpus/scene/
# binary: the first frame of the engine's binary dump cut short, and the bad inputs; zstd: a
# compressed slice; vtk: the first lines of LIGGGHTS's files after their header (the target
# adds the header back), the first byte picking legacy (even) or XML (odd).
head -c 4000 "$root"/fixtures/lmp_formats/packing.bin >corpus/binary/packing-head.bin
cp "$root"/tests/bad_inputs/*.bin corpus/binary/
zstd -q -c corpus/dump/lmp_hooke_history-packing.dump >corpus/zstd/slice.dump.zst 2>/dev/null || true
for f in "$root"/fixtures/liggghts_vtk/*.vtk; do
    { printf '0'; head -n 40 "$f" | tail -n +5; } >"corpus/vtk/$(basename "$f").legacy"
done
for f in "$root"/fixtures/liggghts_vtk/*.vt[ur]; do
    { printf '1'; head -n 40 "$f" | tail -n +2; } >"corpus/vtk/$(basename "$f").xml"
done
echo "corpus/scene: $(ls corpus/scene | wc -l) files"
echo "corpus/dump: $(ls corpus/dump | wc -l) files, corpus/contacts: $(ls corpus/contacts | wc -l) files"
