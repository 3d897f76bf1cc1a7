#!/bin/bash
# Side-by-side time per iteration of boxfddp and Crocoddyl 3.2.1's SolverBoxFDDP on the paper's cart-pole and
# quadrotor oracle cases, in one run: the same case lines, both pinned to one core (taskset), one thread, thread
# CPU time inside each process (first solve untimed), processes alternating round by round.
#
# usage: crates/boxfddp/benches/side_by_side_crocoddyl.sh [OUT_DIR] [ROUNDS] [REPS]
#   OUT_DIR  where the case lines, the JSON lines of every round and summary.json go
#            (default: target/side_by_side_crocoddyl)
#   ROUNDS   alternating rounds (default 5); REPS timed solves per case and round (default 21)
# env: CROC_HARNESS  the Crocoddyl harness (default: ../shared/bench/crocoddyl next to the repository)
#      CROC_DIR      where its setup.sh builds (default: $HOME/crocoddyl-bench); built when missing
#      CPU           the core both tools are pinned to (default 0)
# Requires python3, g++ and network access for the harness's first setup (pip install crocoddyl==3.2.1).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../../.." && pwd)"
OUT=${1:-$ROOT/target/side_by_side_crocoddyl}
ROUNDS=${2:-5}
REPS=${3:-21}
CPU=${CPU:-0}
HARNESS=${CROC_HARNESS:-$ROOT/../shared/bench/crocoddyl}
CROC_DIR=${CROC_DIR:-$HOME/crocoddyl-bench}
CROC="$CROC_DIR/paper_oracles"
mkdir -p "$OUT"
[ -x "$CROC" ] || bash "$HARNESS/setup.sh" "$CROC_DIR"
(cd "$ROOT" && cargo build --release -q -p boxfddp --example paper_cases)
OURS="${CARGO_TARGET_DIR:-$ROOT/target}/release/examples/paper_cases"
DATA="$ROOT/crates/boxfddp/tests/data"
python3 "$HARNESS/make_cases.py" "$DATA/paper_cartpole.json" "$OUT/cartpole.txt" > /dev/null
python3 "$HARNESS/make_cases.py" "$DATA/paper_quadrotor.json" "$OUT/quadrotor.txt" > /dev/null
{
  echo "date: $(date -u +%Y-%m-%dT%H:%M:%SZ)"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | xargs), pinned to core $CPU"
  echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "boxfddp: $(git -C "$ROOT" rev-parse --short HEAD)$(git -C "$ROOT" diff --quiet || echo '+dirty')"
} > "$OUT/machine.txt"
for r in $(seq 1 "$ROUNDS"); do
  # The maze (ours only): the quadrotor's case lines with the collision cost, Crocoddyl's parameters and
  # the project's default.
  for params in crocoddyl default; do
    taskset -c "$CPU" "$OURS" maze 1000 "$REPS" "$params" < "$OUT/quadrotor.txt" > "$OUT/maze_${params}_$r.jsonl"
    taskset -c "$CPU" "$OURS" quadrotor 1000 "$REPS" "$params" < "$OUT/quadrotor.txt" > "$OUT/quadrotor_${params}_$r.jsonl"
  done
  for p in cartpole quadrotor; do
    # Alternate which tool runs first in each round.
    if [ $((r % 2)) -eq 1 ]; then order="croc ours"; else order="ours croc"; fi
    for tool in $order; do
      if [ "$tool" = croc ]; then
        taskset -c "$CPU" "$CROC" solve "$p" 1000 "$REPS" < "$OUT/$p.txt" > "$OUT/${p}_croc_$r.jsonl"
      else
        taskset -c "$CPU" "$OURS" "$p" 1000 "$REPS" < "$OUT/$p.txt" > "$OUT/${p}_ours_$r.jsonl"
      fi
    done
  done
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$OUT/machine.txt"
python3 - "$OUT" "$ROUNDS" <<'PY'
import json, statistics, sys
out, rounds = sys.argv[1], int(sys.argv[2])
summary = {}
for p in ("cartpole", "quadrotor"):
    per_round = {"croc": [], "ours": []}
    ratios = []
    mismatches = set()
    worst_cost = 0.0
    for r in range(1, rounds + 1):
        rows = {t: [json.loads(l) for l in open(f"{out}/{p}_{t}_{r}.jsonl")] for t in ("croc", "ours")}
        for a, b in zip(rows["croc"], rows["ours"]):
            if a["n_iterations"] != b["n_iterations"]:
                mismatches.add(a["i"])
            worst_cost = max(worst_cost, abs(a["cost"] - b["cost"]) / abs(a["cost"]))
        us = {}
        for t in rows:
            iters = sum(c["n_iterations"] for c in rows[t])
            us[t] = sum(c["cpu_us_med"] for c in rows[t]) / iters
            per_round[t].append(us[t])
        ratios.append(us["ours"] / us["croc"])
    s = {
        "cases": len(rows["croc"]),
        "iterations": sum(c["n_iterations"] for c in rows["croc"]),
        "croc_us_per_iteration_median": statistics.median(per_round["croc"]),
        "ours_us_per_iteration_median": statistics.median(per_round["ours"]),
        "ratio_median": statistics.median(ratios),
        "ratio_per_round": ratios,
        "croc_us_per_round": per_round["croc"],
        "ours_us_per_round": per_round["ours"],
        "cases_with_other_iterations": sorted(mismatches),
        "max_rel_cost_difference": worst_cost,
    }
    summary[p] = s
    print(f"{p}: {s['cases']} cases, {s['iterations']} iterations; Crocoddyl {s['croc_us_per_iteration_median']:.1f} us"
          f" per iteration, boxfddp {s['ours_us_per_iteration_median']:.1f} us; ratio {s['ratio_median']:.3f}"
          f" (rounds {min(ratios):.3f}..{max(ratios):.3f}); iterations differ on {len(mismatches)} cases,"
          f" max relative cost difference {worst_cost:.1e}")
def per(t, r):
    rows = [json.loads(l) for l in open(f"{out}/{t}_{r}.jsonl")]
    it = sum(c["n_iterations"] for c in rows)
    fw = sum(c["n_forward"] for c in rows)
    us = sum(c["cpu_us_med"] for c in rows)
    return us / it, us / (it + fw), it, fw
for params in ("crocoddyl", "default"):
    ratios_it, ratios_pass = [], []
    for r in range(1, rounds + 1):
        m, q = per(f"maze_{params}", r), per(f"quadrotor_{params}", r)
        ratios_it.append(m[0] / q[0])
        ratios_pass.append(m[1] / q[1])
    s = {
        "maze_us_per_iteration": m[0], "quadrotor_us_per_iteration": q[0],
        "maze_iterations": m[2], "maze_forward_passes": m[3],
        "quadrotor_iterations": q[2], "quadrotor_forward_passes": q[3],
        "ratio_per_iteration_median": statistics.median(ratios_it),
        "ratio_per_pass_median": statistics.median(ratios_pass),
        "ratio_per_iteration_per_round": ratios_it,
    }
    summary[f"maze_{params}"] = s
    print(f"maze vs obstacle-free quadrotor ({params} parameters, same case lines): per iteration"
          f" {s['ratio_per_iteration_median']:.2f}x ({m[0]:.1f} vs {q[0]:.1f} us in the last round), per"
          f" backward + forward pass {s['ratio_per_pass_median']:.2f}x; maze {m[2]} iterations, {m[3]} forward"
          f" passes, quadrotor {q[2]} and {q[3]}")
json.dump(summary, open(f"{out}/summary.json", "w"), indent=1)
PY
cat "$OUT/machine.txt"
