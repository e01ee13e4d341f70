#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/, clang with ASan and UBSan) into
# build-fuzz/ and runs each on seeds from ../shared/data plus the committed
# corpus of past finds (fuzz/corpus/<target>/).
#
#   scripts/fuzz.sh              the CI run: GD_FUZZ_RUNS runs per target
#                                (default 2000), fixed seed, deterministic
#   scripts/fuzz.sh --time S     longer fuzzing: S seconds per target, new
#                                inputs kept in build-fuzz/corpus/<target>/
#
# Prints one line per target (runs, seconds, crashes); exits 1 when a target
# crashed, leaked, hung or tripped a sanitizer: its input is in
# build-fuzz/artifacts/ (copy it into fuzz/corpus/<target>/ with the fix).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
shared=${GD_SHARED_DIR:-$root/../shared}
runs=${GD_FUZZ_RUNS:-2000}
seconds=""
if [ "${1:-}" = "--time" ]; then seconds=${2:?--time needs seconds}; fi

if ! command -v clang++ >/dev/null; then
  echo "fuzz: clang++ not found (scripts/setup.sh installs clang and libclang-rt-14-dev)" >&2
  exit 1
fi
build=$root/build-fuzz
# -O1 with line tables, as libFuzzer's documentation builds targets: fast to
# compile (CI builds this beside the tests), traces with lines, asserts kept.
cmake -S "$root" -B "$build" -DGD_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_C_FLAGS_FUZZ="-O1 -gline-tables-only" \
  -DCMAKE_CXX_FLAGS_FUZZ="-O1 -gline-tables-only" \
  -DGD_BUILD_TESTS=OFF -DGD_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "${GD_JOBS:-2}" >/dev/null

# Seeds: real files of each reader's kind (at most 20, each under 32 kB, as
# inputs are cut at -max_len), with the format-picking first byte where a
# target has one.
max_len=32768
seed() {  # seed TARGET PREFIX_BYTE FILE...
  local target=$1 prefix=$2 dir=$build/seeds/$1 n=0
  shift 2
  rm -rf "$dir" && mkdir -p "$dir"
  for f in "$@"; do
    [ -f "$f" ] && [ "$(stat -c %s "$f")" -lt $max_len ] || continue
    if [ -n "$prefix" ]; then { printf "\\x$prefix"; cat "$f"; } >"$dir/$n"; else cp "$f" "$dir/$n"; fi
    n=$((n + 1))
    [ $n -lt 20 ] || break
  done
}
files() { find "$shared/data" -type f -iname "$1" 2>/dev/null | sort; }
mapfile -t npy < <(files '*.npy')
mapfile -t pkl < <(files '*.pkl')
mapfile -t obj < <(files '*.obj')
mapfile -t stl < <(files '*.stl')
mapfile -t ply < <(files '*.ply')
mapfile -t xml < <(files '*.xml')
mapfile -t urdf < <(files '*.urdf')
mapfile -t yaml < <(files 'regions*.yaml'; find "$root/benchmarks/annotations" -name '*.yaml')
seed npy_fuzz "" "${npy[@]}"
seed pickle_fuzz "" "${pkl[@]}"
seed npz_fuzz "" "$root"/tests/assets/*.npz
seed regions_fuzz "" "${yaml[@]}"
seed demo_json_fuzz ""
seed mesh_fuzz 00 "${obj[@]}"
small() { [ "$(stat -c %s "$1")" -lt $max_len ]; }
for f in "${stl[@]}"; do small "$f" && { printf '\x01'; cat "$f"; } >"$build/seeds/mesh_fuzz/stl_$(basename "$f")"; done
for f in "${ply[@]}"; do small "$f" && { printf '\x02'; cat "$f"; } >"$build/seeds/mesh_fuzz/ply_$(basename "$f")"; done
# Readers whose real files are all larger than max_len, or not shared, start
# from the small real-format seeds committed in fuzz/corpus/<target>/seed_*.
seed suite_fuzz "" "$root"/benchmarks/*.yaml "$root"/benchmarks/paper/*.yaml
seed dexgraspnet_fuzz ""
seed taskgrasp_fuzz ""
seed predictions_fuzz ""
seed ratings_fuzz ""
seed imported_fuzz ""
seed sheet_fuzz ""
mapfile -t inertia < <(files 'Inertia.yaml')
seed object_fuzz 01 "${inertia[@]}"
seed urdf_fuzz 00 "${xml[@]}"
for f in "${urdf[@]}"; do { printf '\x01'; cat "$f"; } >"$build/seeds/urdf_fuzz/urdf_$(basename "$f")"; done

mkdir -p "$build/artifacts"
# Third-party leaks we cannot fix, each with why (fuzz/lsan.supp).
export LSAN_OPTIONS="suppressions=$root/fuzz/lsan.supp:print_suppressions=0"
failed=0
printf '%-16s %10s %9s %8s\n' target runs seconds crashes
for program in "$build"/fuzz/*_fuzz; do
  target=$(basename "$program")
  corpus=$root/fuzz/corpus/$target
  mkdir -p "$corpus"
  dirs=("$build/seeds/$target" "$corpus")
  limit=(-runs="$runs")
  if [ -n "$seconds" ]; then
    mkdir -p "$build/corpus/$target"
    dirs=("$build/corpus/$target" "${dirs[@]}")
    limit=(-max_total_time="$seconds")
  fi
  log=$build/$target.log
  status=0
  "$program" "${limit[@]}" -seed=1 -max_len=$max_len -timeout=20 -rss_limit_mb=2048 \
    -artifact_prefix="$build/artifacts/$target-" "${dirs[@]}" >"$log" 2>&1 || status=$?
  done_line=$(grep -Eo 'Done [0-9]+ runs in [0-9]+ second' "$log" | tail -1 || true)
  done_runs=$(echo "$done_line" | awk '{print $2}')
  done_seconds=$(echo "$done_line" | awk '{print $5}')
  crashes=0
  if [ "$status" -ne 0 ]; then crashes=1; failed=1; fi
  printf '%-16s %10s %9s %8s\n' "$target" "${done_runs:-?}" "${done_seconds:-?}" "$crashes"
  if [ "$status" -ne 0 ]; then
    echo "fuzz: $target failed (exit $status); the last lines of $log:" >&2
    tail -25 "$log" >&2
  fi
done
exit $failed
