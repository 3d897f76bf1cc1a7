#!/bin/bash
# Side-by-side benchmark of the ripser-rs CLI against its peers on the same inputs, in one run.
#
#   crates/ripser-rs/benches/side_by_side.sh INPUT_DIR OUT_DIR [NAME ...]
#   crates/ripser-rs/benches/side_by_side.sh --table OUT_DIR      (markdown table of OUT_DIR/results.tsv)
#
# NAME is an input file name without extension: NAME.txt is a point cloud, NAME.ldm a
# lower-distance matrix; names starting with sphere_ or torus_ run with --dim 2, all others
# --dim 1. Without NAMEs every *.txt and *.ldm of INPUT_DIR is run. Inputs:
# `cargo run --release -p ripser-rs --example gen_inputs -- INPUT_DIR`.
#
# Each tool runs under `timeout $TIMEOUT /usr/bin/time -f "%e %U %M"` with `ulimit -v $MEM_LIMIT_KB`;
# its barcode is compared with ripser-rs's (the `barcode_diff` example: same multisets of
# intervals up to printing precision). Results: OUT_DIR/results.tsv (one line per run:
# input, tool, status, wall s, user s, peak RSS KB, compute CPU s of the Python call, agreement),
# outputs in OUT_DIR/NAME.TOOL.{out,err}.
#
# The peers are NOT part of the workspace; install them yourself and point the script at them:
#   RIPSER_RS     ripser-rs binary           (default: target/release/ripser-rs; `cargo build --release -p ripser-rs`)
#   BARCODE_DIFF  barcode_diff example       (default: target/release/examples/barcode_diff)
#   RIPSER_CPP    Ripser 1.2 C++ CLI         (optional; e.g. built from Debian's ripser_1.2.1.orig.tar.gz with
#                                             `c++ -std=c++11 ripser.cpp -o ripser -O3 -D NDEBUG`)
#   HOLOS         holos-tda's `holos` CLI    (optional; `cargo install holos-tda`)
#   PEERS_PY      a Python with ripser, gudhi, numpy, scipy (optional; a throwaway venv outside the repo)
#   PEERS_DRIVER  the peer driver script     (required with PEERS_PY; its interface is in BENCHMARKS.md:
#                                             `prep IN OUT.npy lower|points` and `TOOL lower|points DIM IN.npy`
#                                             printing the barcode in Ripser's format, TOOL one of
#                                             ripserpy, gudhi, gudhi-collapse)
#   TOOLS         tools to run (default: rs rs-collapse ripser-cpp ripserpy gudhi-collapse gudhi holos holos-collapse;
#                 also available: rs-t2, rs-collapse-t2 and holos-t2, the same with --threads 2;
#                 tools whose binary is not configured are skipped)
#   SKIP          space-separated NAME.TOOL pairs not to run (e.g. runs known to exceed the limits)
#   TIMEOUT       seconds per run (default 600)
#   MEM_LIMIT_KB  virtual memory limit per run (default 8388608 = 8 GiB)
set -uo pipefail

# table RESULTS.tsv: one markdown row per run; time ratios are peer CPU / ripser-rs CPU (for the
# Python peers the CPU of the call itself, without interpreter start and input loading), memory
# ratios peer peak RSS / ripser-rs peak RSS; "rs" is ripser-rs without, "rs-c" with --collapse.
table() {
    awk -F'\t' 'NR > 1 {
        key = $1 SUBSEP $2
        st[key] = $3; user[key] = $5; rss[key] = $6; cpu[key] = ($7 != "" ? $7 : $5)
        agree[key] = ($8 ~ /^agree/ ? "yes" : ($8 == "" ? "" : "**NO**"))
        if (!($1 in seen)) { seen[$1] = 1; order[++n] = $1 }
        tools[$1] = tools[$1] " " $2
    }
    function ratio(a, b) { return (a == "" || b == "" || b + 0 == 0) ? "" : sprintf("%.2f", a / b) }
    END {
        print "| input | tool | status | CPU s | peak RSS MB | CPU / rs | CPU / rs-c | RSS / rs | RSS / rs-c | barcode = rs |"
        print "|---|---|---|---:|---:|---:|---:|---:|---:|---|"
        for (i = 1; i <= n; i++) {
            name = order[i]; m = split(substr(tools[name], 2), ts, " ")
            r = name SUBSEP "rs"; c = name SUBSEP "rs-collapse"
            for (j = 1; j <= m; j++) {
                k = name SUBSEP ts[j]
                if (st[k] == "skipped") continue
                t = (st[k] == "ok") ? sprintf("%.2f", cpu[k]) : ""
                mb = (st[k] == "ok" && rss[k] != "") ? sprintf("%.0f", rss[k] / 1024) : ""
                okr = (st[r] == "ok"); okc = (st[c] == "ok"); cr = sprintf("%.2f", cpu[r]); cc = sprintf("%.2f", cpu[c])
                printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", name, ts[j], st[k], t, mb,
                    okr ? ratio(t, cr) : "", okc ? ratio(t, cc) : "",
                    okr && mb != "" ? ratio(rss[k], rss[r]) : "", okc && mb != "" ? ratio(rss[k], rss[c]) : "", agree[k]
            }
        }
    }' "$1"
}

if [ "${1:-}" = "--table" ] && [ $# -eq 2 ]; then
    table "$2/results.tsv"
    exit 0
fi
if [ $# -lt 2 ]; then
    sed -n '2,/^set /p' "$0" | sed '$d' | sed 's/^# \{0,1\}//'
    exit 2
fi
IN=$1
OUT=$2
shift 2
ROOT=$(cd "$(dirname "$0")/../../.." && pwd)
TARGET=${CARGO_TARGET_DIR:-$ROOT/target}
RIPSER_RS=${RIPSER_RS:-$TARGET/release/ripser-rs}
BARCODE_DIFF=${BARCODE_DIFF:-$TARGET/release/examples/barcode_diff}
RIPSER_CPP=${RIPSER_CPP:-}
HOLOS=${HOLOS:-}
PEERS_PY=${PEERS_PY:-}
PEERS_DRIVER=${PEERS_DRIVER:-}
TOOLS=${TOOLS:-rs rs-collapse ripser-cpp ripserpy gudhi-collapse gudhi holos holos-collapse}
SKIP=${SKIP:-}
TIMEOUT=${TIMEOUT:-600}
MEM_LIMIT_KB=${MEM_LIMIT_KB:-8388608}
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1

for b in "$RIPSER_RS" "$BARCODE_DIFF"; do
    [ -x "$b" ] || { echo "missing $b (cargo build --release -p ripser-rs --bin ripser-rs --example barcode_diff)" >&2; exit 2; }
done
if [ -n "$PEERS_PY" ] && [ ! -f "$PEERS_DRIVER" ]; then
    echo "PEERS_PY needs PEERS_DRIVER" >&2
    exit 2
fi
mkdir -p "$OUT"
RES=$OUT/results.tsv
[ -f "$RES" ] || printf 'input\ttool\tstatus\twall_s\tuser_s\trss_kb\tcompute_cpu_s\tagreement\n' > "$RES"

if [ $# -eq 0 ]; then
    set -- $(cd "$IN" && ls *.txt *.ldm 2>/dev/null | sed 's/\.[a-z]*$//' | sort -u)
fi

{
    echo "# $(date -u +%FT%TZ) $(uname -srm), $(grep -c ^processor /proc/cpuinfo) CPUs (nproc: $(nproc)), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
    echo "# load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
    echo "# ripser-rs: $("$RIPSER_RS" --version 2>&1)"
    [ -n "$HOLOS" ] && echo "# holos: $("$HOLOS" --version 2>&1)"
    [ -n "$PEERS_PY" ] && echo "# python peers: $("$PEERS_PY" -c 'import ripser, gudhi; print("ripser.py", ripser.__version__, "gudhi", gudhi.__version__)' 2>&1)"
} >> "$OUT/machine.txt"

# run NAME TOOL REFERENCE CMD...: time one run, record it, compare its barcode with REFERENCE.
run() {
    local name=$1 tool=$2 ref=$3
    shift 3
    local base=$OUT/$name.$tool
    case " $SKIP " in *" $name.$tool "*) printf '%s\t%s\tskipped\t\t\t\t\t\n' "$name" "$tool" >> "$RES"; return ;; esac
    ( ulimit -v "$MEM_LIMIT_KB"; timeout "$TIMEOUT" /usr/bin/time -f "%e %U %M" -o "$base.time" "$@" > "$base.out" 2> "$base.err" )
    local rc=$? status=ok
    if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then
        status=timeout
    elif [ $rc -ne 0 ]; then
        if grep -qi -E "memory|bad_alloc|MemoryError|cannot allocate" "$base.err" "$base.time" 2>/dev/null; then status=out-of-memory; else status=fail-$rc; fi
    fi
    local t wall="" user="" rss=""
    t=$(grep -E '^[0-9.]+ [0-9.]+ [0-9]+$' "$base.time" 2>/dev/null | tail -1)
    [ -n "$t" ] && read -r wall user rss <<< "$t"
    local cpu
    cpu=$(grep -o 'compute_cpu_s=[0-9.]*' "$base.err" 2>/dev/null | cut -d= -f2)
    local agree=""
    if [ $status = ok ] && [ -n "$ref" ] && [ -s "$ref" ] && [ "$ref" != "$base.out" ]; then
        agree=$("$BARCODE_DIFF" "$ref" "$base.out" 2>&1 | head -3 | tr '\t\n' '  ')
    fi
    printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$name" "$tool" "$status" "$wall" "$user" "$rss" "${cpu:-}" "$agree" >> "$RES"
    echo "$name $tool: $status wall=$wall user=$user rss_kb=$rss ${cpu:+compute_cpu=$cpu} $agree"
}

for name in "$@"; do
    if [ -f "$IN/$name.txt" ]; then
        file=$IN/$name.txt fmt=point-cloud kind=points
    elif [ -f "$IN/$name.ldm" ]; then
        file=$IN/$name.ldm fmt=lower-distance kind=lower
    else
        echo "no $IN/$name.txt or .ldm" >&2
        continue
    fi
    case $name in sphere_* | torus_*) dim=2 ;; *) dim=1 ;; esac
    npy=$OUT/$name.npy
    if [ -n "$PEERS_PY" ] && [ ! -f "$npy" ]; then
        "$PEERS_PY" "$PEERS_DRIVER" prep "$file" "$npy" "$kind" || { echo "prep failed for $name" >&2; continue; }
    fi
    ref=""
    for tool in $TOOLS; do
        case $tool in
            rs) run "$name" rs "" "$RIPSER_RS" --format $fmt --dim $dim --threads 1 "$file"
                [ -s "$OUT/$name.rs.out" ] && ref=$OUT/$name.rs.out ;;
            rs-collapse) run "$name" rs-collapse "$ref" "$RIPSER_RS" --format $fmt --dim $dim --threads 1 --collapse "$file"
                [ -z "$ref" ] && [ -s "$OUT/$name.rs-collapse.out" ] && ref=$OUT/$name.rs-collapse.out ;;
            rs-t2) run "$name" rs-t2 "$ref" "$RIPSER_RS" --format $fmt --dim $dim --threads 2 "$file" ;;
            rs-collapse-t2) run "$name" rs-collapse-t2 "$ref" "$RIPSER_RS" --format $fmt --dim $dim --threads 2 --collapse "$file" ;;
            ripser-cpp) [ -n "$RIPSER_CPP" ] && run "$name" ripser-cpp "$ref" "$RIPSER_CPP" --format $fmt --dim $dim "$file" ;;
            ripserpy | gudhi | gudhi-collapse)
                [ -n "$PEERS_PY" ] && run "$name" $tool "$ref" "$PEERS_PY" "$PEERS_DRIVER" $tool $kind $dim "$npy" ;;
            holos) [ -n "$HOLOS" ] && run "$name" holos "$ref" "$HOLOS" --format $fmt --dim $dim --threads 1 "$file" ;;
            holos-t2) [ -n "$HOLOS" ] && run "$name" holos-t2 "$ref" "$HOLOS" --format $fmt --dim $dim --threads 2 "$file" ;;
            holos-collapse) [ -n "$HOLOS" ] && run "$name" holos-collapse "$ref" "$HOLOS" --format $fmt --dim $dim --threads 1 --collapse-edges "$file" ;;
            *) echo "unknown tool $tool" >&2 ;;
        esac
    done
done
echo "# load average at end: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$OUT/machine.txt"
