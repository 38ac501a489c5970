#!/usr/bin/env bash
# Sets up, builds and runs every test: the main build's ctest suite, then the codec tests under
# AddressSanitizer + UndefinedBehaviorSanitizer, the streaming tests under ThreadSanitizer, and
# each fuzz target for a bounded time. Fails on the first failing stage.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
JOBS="$(nproc)"
FUZZ_SECONDS="${CODDYAC_FUZZ_SECONDS:-60}"

stage() { echo; echo "=== $* ==="; }

# The sanitizer builds: -O1 with line tables only (-g1) halves their compile time against
# RelWithDebInfo's -O2 -g (the ASan build took 11 of CI's 32 minutes on a 2 GHz Xeon); -g1 keeps
# the line tables that the reports' file and line come from.
SANITIZER_FLAGS=(-DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG"
                 "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG")

# Every ctest run is tallied, and the total is printed as the last line ("N passed, N failed").
PASSED=0
FAILED=0
run_ctest() {
  local log
  log="$(mktemp)"
  local status=0
  ctest "$@" 2>&1 | tee "$log" || status=$?
  local total failed
  total="$(sed -nE 's/.*tests passed, ([0-9]+) tests failed out of ([0-9]+).*/\2/p' "$log" | tail -1)"
  failed="$(sed -nE 's/.*tests passed, ([0-9]+) tests failed out of ([0-9]+).*/\1/p' "$log" | tail -1)"
  rm -f "$log"
  PASSED=$((PASSED + ${total:-0} - ${failed:-0}))
  FAILED=$((FAILED + ${failed:-0}))
  if ((status != 0)); then
    echo "$PASSED passed, $FAILED failed"
    exit "$status"
  fi
}

stage "setup"
bash scripts/setup.sh

# Vulkan tests run on lavapipe (software) with the validation layer; no display needed.
export VK_ICD_FILENAMES="${VK_ICD_FILENAMES:-$(ls /usr/share/vulkan/icd.d/lvp_icd.*.json 2>/dev/null | head -n 1)}"

stage "build (Release, -Werror)"
bash scripts/build.sh

stage "tests"
run_ctest --test-dir build --output-on-failure --parallel "$JOBS" --timeout 900

stage "codec tests under ASan + UBSan"
cmake -S . -B build-asan -G Ninja "${SANITIZER_FLAGS[@]}" -DCODDYAC_WERROR=ON \
  -DCODDYAC_CODEC_ONLY=ON -DCODDYAC_BUILD_BENCHMARKS=OFF -DCODDYAC_SANITIZE="address;undefined" >/dev/null
cmake --build build-asan --parallel "$JOBS"
ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
  run_ctest --test-dir build-asan --output-on-failure --parallel "$JOBS" -L codec --timeout 900

if [[ -f tests/streaming/CMakeLists.txt ]]; then
  stage "streaming tests under ThreadSanitizer"
  cmake -S . -B build-tsan -G Ninja "${SANITIZER_FLAGS[@]}" -DCODDYAC_WERROR=ON \
    -DCODDYAC_BUILD_VULKAN=OFF -DCODDYAC_BUILD_BENCHMARKS=OFF -DCODDYAC_SANITIZE=thread >/dev/null
  cmake --build build-tsan --parallel "$JOBS" --target streaming_test
  TSAN_OPTIONS="halt_on_error=1" run_ctest --test-dir build-tsan --output-on-failure -L streaming --timeout 900
fi

if [[ -f tests/fuzz/CMakeLists.txt ]]; then
  stage "fuzzing (${FUZZ_SECONDS} s per target, ASan + UBSan)"
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCODDYAC_BUILD_FUZZERS=ON -DCODDYAC_BUILD_TESTS=OFF -DCODDYAC_BUILD_BENCHMARKS=OFF \
    -DCODDYAC_BUILD_SAMPLES=OFF -DCODDYAC_BUILD_VULKAN=OFF >/dev/null
  # The targets only: the seed generator (coddyac_fuzz_corpus) needs the whole cooker under clang
  # and ASan, minutes on two cores, and is built when the seeds are (tests/fuzz/README.md).
  cmake --build build-fuzz --parallel "$JOBS" --target fuzz_asset fuzz_connectivity fuzz_geometry fuzz_gltf
  fuzz_log="$(mktemp)"
  fuzz_status=0
  bash tests/fuzz/run_fuzzers.sh build-fuzz "$FUZZ_SECONDS" 2>&1 | tee "$fuzz_log" || fuzz_status=$?
  fuzz_ok="$(grep -cE '^fuzz .* ok$' "$fuzz_log" || true)"
  fuzz_all="$(grep -cE '^fuzz ' "$fuzz_log" || true)"
  PASSED=$((PASSED + fuzz_ok))
  FAILED=$((FAILED + fuzz_all - fuzz_ok))
  rm -f "$fuzz_log"
  if ((fuzz_status != 0)); then
    echo "$PASSED passed, $FAILED failed"
    exit "$fuzz_status"
  fi
fi

echo
echo "all test stages passed"
echo "$PASSED passed, $FAILED failed"
