#!/usr/bin/env bash
# Two builds of meshzipper side by side on the bunny pair (bun000 + bun045) and, if asked, all ten
# scans: the per-stage times each reports (`merge --report`, reading and writing excluded), medians of
# interleaved runs, and the ratio new / base, in one run. Builds nothing.
#
# Usage: bench/compare_builds.sh BASE_BINARY NEW_BINARY
#   e.g. git worktree add /tmp/base <commit> && cmake --preset dev ... in it, then
#        bench/compare_builds.sh /tmp/base/build/app/meshzipper build/app/meshzipper
# Environment: RUNS (default 9) runs of each binary per case, CASES (default "pair"; "pair all"
#              adds the ten scans), THREADS (default 1: issue 3's speed target is about one core).
#
# Why interleaved: this project's machines are virtual, and their speed drifts by up to 20 % from
# minute to minute. Runs of the two binaries taken in turn see the same drift, so their ratio holds
# even when the absolute figures do not.
set -euo pipefail

[[ $# -eq 2 ]] || { sed -n '2,10p' "$0" >&2; exit 2; }
base="$1"
new="$2"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
conf="$here/../../shared/data/bunny/data/bun.conf"
runs="${RUNS:-9}"
cases="${CASES:-pair}"
threads="${THREADS:-1}"
for need in "$base" "$new" "$conf"; do
    [[ -e "$need" ]] || { echo "compare_builds.sh: missing $need" >&2; exit 1; }
done

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
data="$(cd "$(dirname "$conf")" && pwd)"
grep '^bmesh' "$conf" | head -n 2 | sed "s|^bmesh |bmesh $data/|" > "$work/pair.conf"
conf_of() { [[ "$1" == pair ]] && echo "$work/pair.conf" || echo "$conf"; }

for c in $cases; do
    for ((i = 0; i < runs; ++i)); do
        for who in base new; do
            bin="$base"
            [[ "$who" == new ]] && bin="$new"
            "$bin" merge --quiet --threads "$threads" --conf "$(conf_of "$c")" -o "$work/out_$who.ply" \
                --report "$work/${c}_${who}_$i.json"
        done
    done
    # The two binaries must give the same mesh for a speed comparison to mean anything: say so.
    if cmp -s "$work/out_base.ply" "$work/out_new.ply"; then same="identical"; else same="DIFFERENT"; fi
    echo "$same" > "$work/$c.same"
done

python3 - "$work" "$runs" "$cases" "$base" "$new" "$threads" <<'PY'
import json, os, statistics, sys
work, runs, cases, base, new, threads = sys.argv[1], int(sys.argv[2]), sys.argv[3].split(), *sys.argv[4:]
stages = ["preprocess", "index", "erosion", "clipping", "repair", "cleaning", "untangle", "output", "total"]
load = open("/proc/loadavg").read().split()[:3]
print(f"{os.cpu_count()} cores, load average {' '.join(load)}; --threads {threads}; "
      f"medians of {runs} interleaved runs, seconds of zippering (reading and writing excluded)")
print(f"base: {base}\nnew:  {new}")
for case in cases:
    same = open(f"{work}/{case}.same").read().strip()
    print(f"\n{case:10s} {'base s':>9s} {'new s':>9s} {'new/base':>9s}   (output meshes {same})")
    for s in stages:
        def med(who):
            return statistics.median(
                json.load(open(f"{work}/{case}_{who}_{i}.json"))["seconds"].get(s, 0.0) for i in range(runs))
        b, n = med("base"), med("new")
        print(f"{s:10s} {b:9.3f} {n:9.3f} {n / b if b > 0 else float('nan'):9.2f}")
PY
