#!/usr/bin/env bash
# Runs every libFuzzer target of a build for a bounded time, each on a private copy of its seed
# corpus (the committed tests/fuzz/corpus/<target>/, plus the small shared glTF samples when they
# are present), never writing into the repository. Fails if any target finds a crash, a leak, a
# timeout or an out-of-memory input; prints one summary line per target.
#
#   bash tests/fuzz/run_fuzzers.sh BUILD_DIR [SECONDS_PER_TARGET]
#
# Crashing inputs are kept in $CODDYAC_FUZZ_ARTIFACTS (default: a temporary folder that is printed).
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BUILD="${1:?usage: run_fuzzers.sh BUILD_DIR [SECONDS]}"
SECONDS_PER_TARGET="${2:-60}"
[[ "$BUILD" = /* ]] || BUILD="$ROOT/$BUILD"
ASSETS="${CODDYAC_ASSETS:-$ROOT/../shared/assets}"
TARGETS=(fuzz_asset fuzz_connectivity fuzz_geometry fuzz_gltf)

WORK="$(mktemp -d "${TMPDIR:-/tmp}/coddyac_fuzz.XXXXXX")"
ARTIFACTS="${CODDYAC_FUZZ_ARTIFACTS:-$WORK/artifacts}"
mkdir -p "$ARTIFACTS"
cleanup() { rm -rf "$WORK/corpus" "$WORK/tmp"; }
trap cleanup EXIT

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

status=0
found=0
for target in "${TARGETS[@]}"; do
  binary="$BUILD/tests/fuzz/$target"
  if [[ ! -x "$binary" ]]; then
    echo "fuzz: $target not built in $BUILD" >&2
    status=1
    continue
  fi
  found=$((found + 1))
  corpus="$WORK/corpus/$target"
  mkdir -p "$corpus" "$WORK/tmp/$target" "$ARTIFACTS/$target"
  seeds="$ROOT/tests/fuzz/corpus/${target#fuzz_}"
  [[ -d "$seeds" ]] && cp -r "$seeds/." "$corpus/"
  if [[ "$target" == fuzz_gltf && -d "$ASSETS" ]]; then
    # Self-contained shared samples under 32 KB (the .gltf ones need their .bin files: not here).
    find "$ASSETS" -name '*.glb' -size -32k -exec cp {} "$corpus/" \; 2>/dev/null
  fi
  log="$WORK/$target.log"
  TMPDIR="$WORK/tmp/$target" "$binary" "$corpus" -max_total_time="$SECONDS_PER_TARGET" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$ARTIFACTS/$target/" >"$log" 2>&1
  rc=$?
  execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)"
  cov="$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+')"
  features="$(grep -oE 'ft: [0-9]+' "$log" | tail -1 | grep -oE '[0-9]+')"
  units="$(find "$corpus" -type f | wc -l)"
  if [[ $rc -eq 0 ]]; then
    verdict="ok"
  else
    verdict="FAILED (exit $rc; inputs in $ARTIFACTS/$target/)"
    status=1
    echo "----- $target: last lines of its log -----"
    tail -n 60 "$log"
    echo "------------------------------------------"
  fi
  printf 'fuzz %-18s %4ss  execs %-9s cov %-6s ft %-7s corpus %-5s %s\n' "$target" "$SECONDS_PER_TARGET" \
    "${execs:-?}" "${cov:-?}" "${features:-?}" "$units" "$verdict"
done
if [[ $found -eq 0 ]]; then
  echo "fuzz: no fuzz target in $BUILD/tests/fuzz" >&2
  exit 1
fi
[[ $status -eq 0 ]] && rm -rf "$WORK" || echo "fuzz: logs and inputs kept in $WORK"
exit $status
