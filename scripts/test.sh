#!/usr/bin/env bash
# The whole test suite: installs Debian packages if missing, then
#  1. Release build with warnings as errors, every test (CTest + GoogleTest), including the `long`
#     statistical tests (Monte Carlo, multi-seed noise fits, big Allan runs), the structure check and
#     the install check; then the Debian package is built and checked (scripts/check_package.sh);
#  2. ASan+UBSan build, every test except the `long` ones (ctest -LE long): they exercise the same
#     code as the short tests, only with more seeds and samples, and are the slowest under the sanitizers;
#  3. the libFuzzer targets of fuzz/ (clang, ASan + UBSan), FUZZ_SECONDS (default 20) s each on the seed
#     corpus (scripts/fuzz.sh, docs/fuzzing.md); any crash, hang or sanitizer report fails.
# Usage: scripts/test.sh   (env: JOBS=N, MEMSNAV_SKIP_SANITIZE=1 to run only pass 1, MEMSNAV_SKIP_FUZZ=1
#                           to skip pass 3,
#                           the structure check fails on file/function lengths: MEMSNAV_STRUCTURE_STRICT is ON)
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
JOBS=${JOBS:-$(nproc)}
LAUNCHER=""; command -v ccache >/dev/null && LAUNCHER="-DCMAKE_CXX_COMPILER_LAUNCHER=ccache"
start=$SECONDS

echo "== pass 1: Release, -Werror"
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release -DMEMSNAV_WARNINGS_AS_ERRORS=ON $LAUNCHER >/dev/null
cmake --build build/release -j "$JOBS"
ctest --test-dir build/release -j "$JOBS" --output-on-failure --timeout 900
echo "== package: .deb"
./scripts/check_package.sh build/release
echo "== pass 1 done in $((SECONDS - start)) s"

if [ "${MEMSNAV_SKIP_SANITIZE:-0}" != 1 ]; then
  echo "== pass 2: ASan + UBSan (without the long tests)"
  # -g1: line tables are enough for sanitizer stack traces; full -g only adds compile and link time.
  # -O1: what the sanitizers' authors recommend; a fifth less compile time than -O2 for slower tests.
  cmake -S . -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
        -DMEMSNAV_WARNINGS_AS_ERRORS=ON \
        -DMEMSNAV_SANITIZE="address;undefined" -DMEMSNAV_BUILD_BENCH=OFF $LAUNCHER >/dev/null
  cmake --build build/asan -j "$JOBS"
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/asan -j "$JOBS" --output-on-failure --timeout 1800 -LE long
fi
if [ "${MEMSNAV_SKIP_FUZZ:-0}" != 1 ]; then
  echo "== pass 3: fuzz targets (libFuzzer, ASan + UBSan)"
  fuzz_start=$SECONDS
  JOBS=$JOBS ./scripts/fuzz.sh
  echo "== pass 3 done in $((SECONDS - fuzz_start)) s"
fi
echo "== all tests passed in $((SECONDS - start)) s"
