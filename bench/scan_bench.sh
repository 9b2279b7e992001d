#!/bin/sh
# Scan to volume benchmark, with CGAL's Poisson reconstruction side by side on the same inputs.
#
#   bench/scan_bench.sh [BUILD_DIR] [REPEATS]      (run from the repository root)
#
# For head.off, kitten.xyz and bunny.obj at 64^3, 128^3 and 256^3: wall time, peak memory (max RSS of
# the process) and the residual (mean / max distance from the input points to the surface, as a
# fraction of the bounding-box diagonal), median of REPEATS runs (default 3), each in its own
# process. Then CGAL (libcgal-dev, installed here if missing; the tests never need it) on the same
# files: its own normal estimation when the file has none, Poisson, and its mesher at default and
# at finer settings, residual measured by the same code on its mesh. Then the growth curve: the
# bunny subsampled or replicated with jitter to 10k, 30k, 100k and 300k points, at 128^3, and the
# large scans: 300k, 1M, 2M and 3M points at 256^3 with two threads.
# Prints markdown tables; docs/performance/scan.md holds a run.
set -eu

build=${1:-build-bench-scan}
repeats=${2:-3}
models=../shared/data/models
[ -d "$models" ] || models=$(cd "$(dirname "$0")/../.." && pwd)/shared/data/models
work=$(mktemp -d /tmp/furrow-scan-bench-XXXXXX)
trap 'rm -rf "$work"' EXIT

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" --target bench_scan furrow_scan -j2 >/dev/null
bench="$build/bin/bench_scan"

have_cgal=1
if ! dpkg -s libcgal-dev >/dev/null 2>&1; then
  echo "installing libcgal-dev for the comparison..." >&2
  (apt-get install -y libcgal-dev >/dev/null 2>&1 || { apt-get update >/dev/null 2>&1 && apt-get install -y libcgal-dev >/dev/null 2>&1; }) || have_cgal=0
fi
cgal="$build/bin/cgal_poisson"
if [ "$have_cgal" = 1 ] && { [ ! -x "$cgal" ] || [ bench/cgal/cgal_poisson.cpp -nt "$cgal" ]; }; then
  echo "building the CGAL comparison..." >&2
  g++ -O2 -DNDEBUG -std=c++20 -I. -I/usr/include/eigen3 bench/cgal/cgal_poisson.cpp \
    "$build/lib/libfurrow_scan.a" "$build/lib/libfurrow_volume.a" "$build/lib/libfurrow_fixed.a" \
    -lgmp -lmpfr -lpthread -o "$cgal" || have_cgal=0
fi

# value of key=value in a line
field() { printf '%s\n' "$2" | tr ' ' '\n' | sed -n "s/^$1=//p" | head -n 1; }
median() { sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

# ours FILE RES -> "seconds peak_mb mean max levels grid farthest_crossing points"
ours() {
  : >"$work/runs"
  i=0
  while [ "$i" -lt "$repeats" ]; do
    line=$("$bench" build "$1" --res "$2" | head -n 1)
    echo "$line" >>"$work/runs"
    i=$((i + 1))
  done
  s=$(while read -r l; do field seconds "$l"; done <"$work/runs" | median)
  m=$(while read -r l; do field peak_mb "$l"; done <"$work/runs" | median)
  echo "$s $m $(field residual_mean "$line") $(field residual_max "$line") $(field levels "$line") $(field grid "$line") $(field farthest_crossing "$line") $(field points "$line")"
}

# theirs FILE RADIUS DISTANCE -> "total normals peak_mb mean max faces"
theirs() {
  : >"$work/cruns"
  i=0
  while [ "$i" -lt "$repeats" ]; do
    line=$("$cgal" "$1" "$work/cgal.off" "$2" "$3")
    echo "$line" >>"$work/cruns"
    i=$((i + 1))
  done
  t=$(while read -r l; do field total "$l"; done <"$work/cruns" | median)
  n=$(while read -r l; do field normals "$l"; done <"$work/cruns" | median)
  m=$(while read -r l; do field peak_mb "$l"; done <"$work/cruns" | median)
  r=$("$bench" mesh-residual "$1" "$work/cgal.off")
  echo "$t $n $m $(field residual_mean "$r") $(field residual_max "$r") $(field faces "$line")"
}

pct() { awk -v v="$1" 'BEGIN { printf "%.3f %%", 100 * v }'; }

echo "machine: $(nproc) cores, $(sed -n 's/^model name[^:]*: //p' /proc/cpuinfo | head -n 1), load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "median of $repeats runs each"
echo
echo "| model | points | grid | levels | wall s | peak MB | residual mean | residual max | farthest crossing |"
echo "|---|---:|---|---:|---:|---:|---:|---:|---:|"
for m in head.off kitten.xyz bunny.obj; do
  for res in 64 128 256; do
    set -- $(ours "$models/$m" "$res")
    echo "| $m | $8 | $6 | $5 | $1 | $2 | $(pct "$3") | $(pct "$4") | $(pct "$7") |"
  done
done

if [ "$have_cgal" = 1 ]; then
  echo
  echo "CGAL $(dpkg-query -W -f '${Version}' libcgal-dev) Poisson (single-threaded; normals by jet fitting + MST when the file has none):"
  echo
  echo "| model | mesher (radius, distance) | wall s | of which normals | peak MB | faces | residual mean | residual max |"
  echo "|---|---|---:|---:|---:|---:|---:|---:|"
  for m in head.off kitten.xyz bunny.obj; do
    for settings in "30 0.375" "5 0.1"; do
      set -- $settings
      radius=$1 distance=$2
      set -- $(theirs "$models/$m" "$radius" "$distance")
      echo "| $m | $radius, $distance | $1 | $2 | $3 | $6 | $(pct "$4") | $(pct "$5") |"
    done
  done
fi

echo
echo "Growth (bunny points subsampled, or replicated with a jitter of 0.3 spacings, at 128^3):"
echo
echo "| points | wall s | peak MB | s per 100k points | residual mean |"
echo "|---:|---:|---:|---:|---:|"
for n in 10000 30000 100000 300000; do
  "$bench" make-points "$models/bunny.obj" "$n" "$work/grow.xyz" 7
  set -- $(ours "$work/grow.xyz" 128)
  per=$(awk -v s="$1" -v n="$n" 'BEGIN { printf "%.2f", s / n * 100000 }')
  echo "| $n | $1 | $2 | $per | $(pct "$3") |"
done

echo
echo "Large scans (the same bunny replicated, at 256^3, two threads, one run each: minutes per run):"
echo
echo "| points | fitted | wall s | normals s | fit s | grid s | peak MB | residual mean | residual max |"
echo "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
# One row: N points built at 256^3 on two threads.
large_row() {
  "$bench" make-points "$models/bunny.obj" "$1" "$work/large.xyz" 1
  line=$("$bench" build "$work/large.xyz" --res 256 --threads 2 | head -n 1)
  echo "| $1 | $(field fitted "$line") | $(field seconds "$line") | $(field normals "$line") | $(field fit "$line") | $(field grid_time "$line") | $(field peak_mb "$line") | $(pct "$(field residual_mean "$line")") | $(pct "$(field residual_max "$line")") |"
}
for n in 300000 1000000 2000000 3000000; do large_row "$n"; done
