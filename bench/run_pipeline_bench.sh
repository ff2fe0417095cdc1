#!/usr/bin/env bash
# meshzipper merge against Open3D's screened Poisson (depth 9) on the bunny pair (bun000 + bun045)
# and on all ten scans: median wall time of hyperfine runs and peak memory (/usr/bin/time -v), side
# by side with their ratio, in one run. Builds nothing.
#
# Usage: bench/run_pipeline_bench.sh [BUILD_DIR]     (default: build; needs BUILD_DIR/app/meshzipper)
# Environment: RUNS (default 5) timed runs per case, WARMUP (default 1) untimed runs before them,
#              CASES (default "pair all"), DEPTH (default 9) of the Poisson octree.
# Every timed run goes through GNU time, so the peak RSS quoted is the median over the same runs.
# On a shared machine wall time depends on the load; the CPU seconds (user + system) are printed too.
# Needs: hyperfine, GNU time (/usr/bin/time), /usr/bin/python3 with python3-open3d.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(dirname "$here")"
build="${1:-$root/build}"
meshzipper="$build/app/meshzipper"
conf="$root/../shared/data/bunny/data/bun.conf"
runs="${RUNS:-5}"
warmup="${WARMUP:-1}"
cases="${CASES:-pair all}"
depth="${DEPTH:-9}"

for need in "$meshzipper" "$conf" /usr/bin/time /usr/bin/python3; do
    [[ -e "$need" ]] || { echo "run_pipeline_bench.sh: missing $need" >&2; exit 1; }
done
command -v hyperfine >/dev/null || { echo "run_pipeline_bench.sh: hyperfine not installed (apt-get install hyperfine)" >&2; exit 1; }
/usr/bin/python3 -c 'import open3d' 2>/dev/null || { echo "run_pipeline_bench.sh: /usr/bin/python3 lacks open3d (apt-get install python3-open3d)" >&2; exit 1; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# The pair as its own project: the first two bmesh lines of bun.conf, with absolute paths.
data="$(cd "$(dirname "$conf")" && pwd)"
grep '^bmesh' "$conf" | head -n 2 | sed "s|^bmesh |bmesh $data/|" > "$work/pair.conf"

conf_of() { [[ "$1" == pair ]] && echo "$work/pair.conf" || echo "$conf"; }
zipper_cmd() { echo "$meshzipper merge --quiet --conf $(conf_of "$1") -o $work/zip_$1.ply"; }
poisson_cmd() { echo "/usr/bin/python3 $here/open3d_poisson.py $(conf_of "$1") --depth $depth --out $work/poisson_$1.ply"; }

# hyperfine's median wall time, and mean CPU time (user + system), in seconds.
median_s() { python3 -c 'import json,sys; print("%.2f" % json.load(open(sys.argv[1]))["results"][0]["median"])' "$1"; }
cpu_s() { python3 -c 'import json,sys; r=json.load(open(sys.argv[1]))["results"][0]; print("%.2f" % (r["user"] + r["system"]))' "$1"; }
# The median of the peak RSS values (KiB, one per line) GNU time appended, in MB.
median_mb() { python3 -c 'import statistics,sys; print("%.0f" % (statistics.median(int(l) for l in open(sys.argv[1]) if l.strip()) / 1024))' "$1"; }

# bench_one NAME COMMAND: hyperfine over COMMAND wrapped in GNU time (appending the peak RSS).
bench_one() {
    local name="$1" cmd="$2"
    : > "$work/$name.mem"  # the warm-up runs add their peaks too: they do not change the median
    hyperfine --warmup "$warmup" --runs "$runs" --export-json "$work/$name.json" \
        "/usr/bin/time -f %M -a -o $work/$name.mem $cmd" >&2
}

declare -A zip_s poi_s zip_cpu poi_cpu zip_mb poi_mb
for c in $cases; do
    echo "== $c: meshzipper merge" >&2
    bench_one "zip_$c" "$(zipper_cmd "$c")"
    echo "== $c: Open3D Poisson depth $depth" >&2
    bench_one "poi_$c" "$(poisson_cmd "$c")"
    zip_s[$c]="$(median_s "$work/zip_$c.json")"
    poi_s[$c]="$(median_s "$work/poi_$c.json")"
    zip_cpu[$c]="$(cpu_s "$work/zip_$c.json")"
    poi_cpu[$c]="$(cpu_s "$work/poi_$c.json")"
    zip_mb[$c]="$(median_mb "$work/zip_$c.mem")"
    poi_mb[$c]="$(median_mb "$work/poi_$c.mem")"
    for tool in zip poisson; do
        "$meshzipper" info "$work/${tool}_$c.ply" | grep -E '^  (vertices|faces|boundary|non-manifold) ' |
            sed "s/^/   $tool $c:/" >&2
    done
done

echo
echo "$(date -u +%F) $(nproc) cores (load average $(cut -d' ' -f1-3 /proc/loadavg)); medians of $runs runs after $warmup warm-up"
fmt='%-5s %12s %12s %9s %13s %13s %9s %11s %11s\n'
printf "$fmt" case "zip wall s" "Poisson s" ratio "zip CPU s" "Poisson CPU" ratio "zip peakMB" "Poi peakMB"
ratio() { python3 -c "print('%.2f' % ($1 / $2))"; }
for c in $cases; do
    printf "$fmt" "$c" "${zip_s[$c]}" "${poi_s[$c]}" "$(ratio "${zip_s[$c]}" "${poi_s[$c]}")" \
        "${zip_cpu[$c]}" "${poi_cpu[$c]}" "$(ratio "${zip_cpu[$c]}" "${poi_cpu[$c]}")" "${zip_mb[$c]}" "${poi_mb[$c]}"
done
echo "(wall = median elapsed; CPU = mean user+system; ratio = meshzipper / Poisson, below 1 means meshzipper is faster)"
