#!/bin/bash
# Writes the seed corpora of the two fuzz targets into corpus/ (gitignored): the repository's dataset
# fixture (version 1), the same dataset re-encoded as version 2 (and clustered), and a model trained on it,
# each as a whole file (mode byte 0) and as a bare payload (mode byte 1).
# Usage: crates/memory-of-motion/fuzz/make_seeds.sh   (needs the `mom` binary: MOM=path or on PATH)
set -euo pipefail
cd "$(dirname "$0")"
MOM=${MOM:-mom}
D=corpus/dataset_decode M=corpus/model_decode W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
mkdir -p "$D" "$M"
FIX=../tests/data/zero_start_v1.momd
"$MOM" cluster "$FIX" --out "$W/c" --threads 1 >/dev/null 2>&1
"$MOM" train "$W/c/labelled.momd" --out "$W/m.mom" >/dev/null 2>&1
whole() { { printf '\x00'; cat "$1"; } > "$2"; }
payload() { { printf "\\x$3"; tail -c +"$4" "$1"; } > "$2"; }  # file, seed, mode byte, first payload byte (1-based)
whole "$FIX" "$D/v1_whole"
payload "$FIX" "$D/v1_payload" 03 29
whole "$W/c/labelled.momd" "$D/v2_clustered_whole"
payload "$W/c/labelled.momd" "$D/v2_clustered_payload" 01 29
whole "$W/m.mom" "$M/model_whole"
# The model's payload follows its one-line JSON header.
hdr=$(head -n1 "$W/m.mom" | wc -c)
payload "$W/m.mom" "$M/model_payload" 01 $((hdr + 1))
echo "seeds: $(ls "$D" | wc -l) dataset_decode, $(ls "$M" | wc -l) model_decode"
