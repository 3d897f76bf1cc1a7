#!/bin/bash
# Writes small seed corpora for the two fuzz targets into corpus/ (gitignored).
# Usage: crates/ripser-rs/fuzz/make_seeds.sh   (from anywhere; needs bash and printf)
set -euo pipefail
cd "$(dirname "$0")"
P=corpus/parse_input C=corpus/compute
mkdir -p "$P" "$C"
hdr() { printf "\\x$(printf %02x "$1")\\x$(printf %02x "$2")\\x$(printf %02x "$3")\\x$(printf %02x "$4")"; }
# format indices: 0 lower, 1 upper, 2 distance, 3 point-cloud, 4 sparse, 5 dipha, 6 binary
{ hdr 0 1 0 0; printf '\n1\n1.4142,1\n1,1.4142,1\n'; } > "$P/lower_square"
{ hdr 0 66 1 3; printf '1\n2 2\n3,3,3\n1,2,3,4\n'; } > "$P/lower_ties_thr"
{ hdr 1 2 2 0; printf '1,1.4142,1\n1,1.4142\n1\n'; } > "$P/upper_square"
{ hdr 2 5 0 0; printf '0,1,2\n1,0,1\n2,1,0\n'; } > "$P/distance_3"
{ hdr 3 1 0 0; printf '0,0\n1,0\n1,1\n0,1\n0.5,0.5\n'; } > "$P/points_square"
{ hdr 3 14 3 0; printf '0 0 0\n1 0 0\n0 1 0\n0 0 1\n1 1 1\n'; } > "$P/points_3d"
{ hdr 4 1 0 0; printf '0 1 1\n1 2 1\n2 3 1\n3 0 1\n0 2 1.5\n'; } > "$P/sparse_cycle"
{ hdr 4 65 0 2; printf '0 1 1\n1 2 1\n2 0 2\n'; } > "$P/sparse_thr"
# DIPHA: magic 8067171840, type 7, n = 3, then the 3x3 matrix as f64 little-endian.
dipha() { # n then n*n doubles given as hex words
  local n=$1; shift
  hdr 5 1 0 0
  printf '\x00\x46\xd7\xe0\x01\x00\x00\x00' # 8067171840 little-endian
  printf '\x07\x00\x00\x00\x00\x00\x00\x00'
  printf "\\x$(printf %02x "$n")\\x00\\x00\\x00\\x00\\x00\\x00\\x00"
  for v in "$@"; do printf "$v"; done
}
Z='\x00\x00\x00\x00\x00\x00\x00\x00' O='\x00\x00\x00\x00\x00\x00\xf0\x3f' T='\x00\x00\x00\x00\x00\x00\x00\x40'
dipha 3 "$Z" "$O" "$T" "$O" "$Z" "$O" "$T" "$O" "$Z" > "$P/dipha_3"
# binary: lower triangle of 4 points as f32 (1, 1.5, 1, 1, 1.5, 1).
F1='\x00\x00\x80\x3f' F15='\x00\x00\xc0\x3f'
{ hdr 6 1 0 0; printf "$F1$F15$F1$F1$F15$F1"; } > "$P/binary_square"
# compute: n, flags, modulus, threshold, cap, then distance bytes.
printf '\x04\x01\x00\x00\x00\x01\x02\x01\x01\x02\x01' > "$C/square_lower64"
printf '\x06\x12\x01\x00\x00\x01\x01\x02\x03\x01\x02\x01\x02\x03\x01\x02\x01\x01\x02\x01' > "$C/f32_dim2"
printf '\x05\x2a\x00\x00\x00\x01\x02\x03\x04\x01\x02\x03\x01\x02\x01' > "$C/full_dim0"
printf '\x05\x31\x00\x00\x00\x00\x00\x01\x00\x00\x01\x01\x01\x02\x02' > "$C/points"
printf '\x04\x41\x00\x00\x00\x00\x01\x01\x01\x02\x01\x02\x03\x01\x03\x00\x02' > "$C/sparse"
echo "seeds: $(ls "$P" | wc -l) parse_input, $(ls "$C" | wc -l) compute"
