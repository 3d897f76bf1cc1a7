"""Fallback chains computed from a warm-start benchmark's per-start records.

    python3 scripts/analysis/fallback_chains.py results/warmstart/cartpole/runs.json moe,knn,cold moe,cold

A chain solves from each method's guess in turn until a solve meets the family's success rule (a check a
deployment can make after each solve). Every run of `cargo xtask warmstart` solves every start from every
method's guess independently, so a chain's outcome per start is exactly the sequence of those recorded
runs: its success is that of the first successful run, its cost the sum of the runs' iterations and
seconds up to it. Prints success rate, iterations and seconds per start, and both as a ratio of the
chain's first method alone.
"""

import json
import sys


def chain(records, index, order):
    ok, iterations, seconds = 0, 0.0, 0.0
    for start in records["starts"]:
        for method in order:
            run = start["runs"][index[method]]
            iterations += run.get("total_iterations", run["iterations"])
            seconds += run["seconds"]
            if run["success"]:
                ok += 1
                break
    n = len(records["starts"])
    return ok / n, iterations / n, seconds / n


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    records = json.load(open(sys.argv[1]))
    index = {m: i for i, m in enumerate(records["methods"])}
    for spec in sys.argv[2:]:
        order = spec.split(",")
        unknown = [m for m in order if m not in index]
        if unknown:
            sys.exit(f"unknown methods {unknown}; the records hold {records['methods']}")
        s, it, sec = chain(records, index, order)
        _, it0, sec0 = chain(records, index, order[:1])
        print(f"{spec:30} success {100 * s:5.1f} %  iterations {it:6.1f} ({it / it0:.2f}x)  "
              f"seconds {1e3 * sec:6.2f} ms ({sec / sec0:.2f}x)")


if __name__ == "__main__":
    main()
