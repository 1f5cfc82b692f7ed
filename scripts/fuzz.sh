#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang (ASan + UBSan, build/fuzz) and runs each for a bounded
# time on a seed corpus cut at run time from the project's files and ../shared/data (docs/fuzzing.md).
# Prints per target the executions run and the crashes found; fails on any crash, hang (-timeout), memory
# blow-up (-rss_limit_mb) or sanitizer report. Findings are left in build/fuzz/artifacts/<target>/.
# Usage: scripts/fuzz.sh [TARGET...]   (default: every target)
#   env: FUZZ_SECONDS=20 (per target), FUZZ_SEED=1, FUZZ_MAX_LEN=8192 (bytes), JOBS=N (build, and targets run at a time),
#        MEMSNAV_SHARED_DATA_DIR (default ../shared/data; seeds from it are skipped when it is missing)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
SECONDS_EACH=${FUZZ_SECONDS:-20}
# Seeded: the same binary and corpus explore the same inputs in the same order (how far they get in the
# time depends on the machine); FUZZ_SEED=0 lets libFuzzer pick one (a longer hunt).
SEED=${FUZZ_SEED:-1}
MAX_LEN=${FUZZ_MAX_LEN:-8192}
JOBS=${JOBS:-$(nproc)}
SHARED=${MEMSNAV_SHARED_DATA_DIR:-$ROOT/../shared/data}
BUILD=build/fuzz
ALL=(csv_source table_reader legacy_folder imu_tk mpu6050 profile_yaml scenario_yaml spec_measurements calibration
     xio rtkimu pyshoe_mat rtklib_pos run_store serial_stream telemetry nav_config rtk_tag reference_csv users_file source_spec)
TARGETS=("$@"); [ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL[@]}")
CXX=${FUZZ_CXX:-clang++}
command -v "$CXX" >/dev/null || { echo "fuzz: $CXX not found (scripts/deps.sh installs clang)" >&2; exit 1; }
start=$SECONDS

LAUNCHER=""; command -v ccache >/dev/null && LAUNCHER="-DCMAKE_CXX_COMPILER_LAUNCHER=ccache"
# -O1 -g1: libFuzzer's recommended optimisation; line tables for the sanitizer reports. NDEBUG is not
# defined, so assertions are findings too.
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_CXX_COMPILER="$CXX" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DMEMSNAV_FUZZ=ON -DMEMSNAV_SANITIZE="address;undefined" \
      -DMEMSNAV_BUILD_TESTS=OFF -DMEMSNAV_BUILD_BENCH=OFF $LAUNCHER >/dev/null
cmake --build "$BUILD" -j "$JOBS" --target $(printf 'fuzz_%s ' "${TARGETS[@]}") >"$BUILD/build.log" 2>&1 ||
  { tail -40 "$BUILD/build.log"; exit 1; }
echo "== fuzz: built in $((SECONDS - start)) s"

# ---- seed corpus: small slices only (first lines, at most 4 KiB), never whole big files ----
CORPUS=$BUILD/corpus
rm -rf "$CORPUS"
seed() {  # seed TARGET NAME FILE [LINES]: the first LINES lines (default 60) of FILE, cut at 4 KiB
  local t=$1 name=$2 f=$3 n=${4:-60}
  [ -f "$f" ] || return 0
  mkdir -p "$CORPUS/$t"
  { head -n "$n" "$f" || true; } | head -c 4096 >"$CORPUS/$t/$name"  # the first head may see SIGPIPE
}
seed_xz() {  # seed_xz TARGET NAME FILE.xz: its first 40 lines, compressed again
  local t=$1 name=$2 f=$3
  [ -f "$f" ] && command -v xz >/dev/null || return 0
  mkdir -p "$CORPUS/$t"
  { xz -dc "$f" 2>/dev/null || true; } | head -n 40 | xz -c >"$CORPUS/$t/$name"
}
seed_parts() {  # seed_parts TARGET NAME FILE... : the first 30 lines of each file, joined by NUL bytes
  local t=$1 name=$2; shift 2
  local f; for f in "$@"; do [ -f "$f" ] || return 0; done
  mkdir -p "$CORPUS/$t"
  local out=$CORPUS/$t/$name first=1
  : >"$out"
  for f in "$@"; do
    [ $first = 1 ] || printf '\0' >>"$out"
    first=0
    { head -n 30 "$f" || true; } | head -c 2048 >>"$out"
  done
}
GOLDEN=tests/legacy/data/golden
MPU=$SHARED/mpu6050-set2
for t in csv_source table_reader; do
  seed $t sample-run data/sample-run.csv
  seed $t timing $GOLDEN/timing.txt
  seed $t mpu6050 "$MPU/full-sphere/mpu6050.csv"
  seed $t hmc5883l "$MPU/full-sphere/hmc5883l.csv"
  seed $t sensor-stats "$MPU/full-sphere/sensor-stats.csv"
  seed $t xsens "$SHARED/imu_tk-xsens/xsens_acc.mat"
  seed $t nbs14 "$SHARED/allan-reference/nbs14/nbs14_10_frequency.txt"
  seed $t phase "$SHARED/allan-reference/phasedat/PHASE.DAT"
  seed $t adev "$SHARED/allan-reference/phasedat/phase_dat_adev.txt"
  seed_xz $t adis-xz "$SHARED/adis16405-static/adis_16405_imu2.csv.xz"
done
for f in "$SHARED"/*/*.csv "$SHARED"/*/*/*.csv; do  # the navigation data's text tables, where present
  [ -f "$f" ] || continue
  case $f in */mpu6050-set2/*) continue ;; esac
  seed csv_source "nav-$(basename "$(dirname "$f")")-$(basename "$f")" "$f"
done
seed_parts legacy_folder golden $GOLDEN/timing.txt $GOLDEN/accelx.txt $GOLDEN/accely.txt $GOLDEN/gyro.txt $GOLDEN/cal.txt
seed_parts legacy_folder golden-nocal $GOLDEN/timing.txt $GOLDEN/accelx.txt $GOLDEN/accely.txt $GOLDEN/gyro.txt
seed_parts imu_tk xsens "$SHARED/imu_tk-xsens/xsens_acc.mat" "$SHARED/imu_tk-xsens/xsens_gyro.mat"
seed imu_tk xsens-acc "$SHARED/imu_tk-xsens/xsens_acc.mat"
for d in full-sphere pan-along-x-pointing-forward unmoved-with-x-pointing-forward; do
  seed mpu6050 "$d" "$MPU/$d/mpu6050.csv"
done
for f in profiles/*.yaml; do seed profile_yaml "$(basename "$f")" "$f" 400; done
for f in scenarios/*.yaml; do seed scenario_yaml "$(basename "$f")" "$f" 400; done
seed spec_measurements spec-measurements data/report-2007/spec-measurements.yaml 400
for f in fuzz/seeds/calibration/* "$SHARED"/imu_tk-xsens/*.calib; do seed calibration "$(basename "$f")" "$f" 400; done
seed xio short_walk "$SHARED/xio-ngimu-loop/short_walk.csv"
seed rtkimu imu_1730_sf "$SHARED/rtk-imu-walk/imu_1730_sf.csv"
seed rtkimu imu_1730 "$SHARED/rtk-imu-walk/imu_1730.csv"
seed rtklib_pos gnss_1730_sf "$SHARED/rtk-imu-walk/gnss_1730_sf.pos" 80
for f in "$SHARED"/pyshoe-vicon/2017-11-22-11-22-03.mat; do  # binary: the first 4 KiB (header and start)
  [ -f "$f" ] && mkdir -p "$CORPUS/pyshoe_mat" && head -c 4096 "$f" >"$CORPUS/pyshoe_mat/head.mat"
done
for f in data/nav/*.yaml; do seed nav_config "$(basename "$f")" "$f" 400; done
# rtk_tag: the raw log's first 60 lines, a NUL, the tag's header and first 24 records (they name bytes of
# those lines)
if [ -f "$SHARED/rtk-imu-walk/imu_1730.csv" ] && [ -f "$SHARED/rtk-imu-walk/imu_1730.csv.tag" ]; then
  mkdir -p "$CORPUS/rtk_tag"
  { { head -n 60 "$SHARED/rtk-imu-walk/imu_1730.csv" || true; } | head -c 4096; printf '\0'
    head -c $((76 + 8 * 24)) "$SHARED/rtk-imu-walk/imu_1730.csv.tag"; } >"$CORPUS/rtk_tag/imu_1730"
fi
for t in nav_config reference_csv run_store serial_stream telemetry users_file source_spec; do  # hand-made seeds (fuzz/seeds/<target>/, docs/fuzzing.md)
  for f in fuzz/seeds/$t/*; do [ -f "$f" ] && mkdir -p "$CORPUS/$t" && cp "$f" "$CORPUS/$t/"; done
done
# Inputs that once failed are seeds too (tests/io/fuzz_regressions/<target>/).
for t in "${ALL[@]}"; do
  for f in tests/io/fuzz_regressions/$t/*; do [ -f "$f" ] && mkdir -p "$CORPUS/$t" && cp "$f" "$CORPUS/$t/"; done
done

# ---- run ----
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# JOBS targets at a time (each libFuzzer process is single-threaded), each with its own scratch folder.
run_target() {
  local t=$1 art=$BUILD/artifacts/$1 log=$BUILD/logs/$1.log rc=0
  rm -rf "$art" "$BUILD/tmp/$t"; mkdir -p "$art" "$BUILD/logs" "$CORPUS/$t" "$BUILD/tmp/$t"
  TMPDIR=$ROOT/$BUILD/tmp/$t "$BUILD/bin/fuzz_$t" "$CORPUS/$t" -seed="$SEED" -max_total_time="$SECONDS_EACH" \
      -max_len="$MAX_LEN" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$art/" >"$log" 2>&1 || rc=$?
  echo "$rc" >"$BUILD/logs/$t.rc"
}
for t in "${TARGETS[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n || true; done
  run_target "$t" &
done
wait
failed=()
printf '%-18s %12s %9s %8s  %s\n' target executions exec/s crashes status
for t in "${TARGETS[@]}"; do
  log=$BUILD/logs/$t.log
  rc=$(cat "$BUILD/logs/$t.rc" 2>/dev/null || echo "?")
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  crashes=$(find "$BUILD/artifacts/$t" -type f | wc -l)
  status=ok
  if [ "$rc" != 0 ] || [ "$crashes" -gt 0 ]; then status="FAILED (exit $rc, see $log)"; failed+=("$t"); fi
  printf '%-18s %12s %9s %8s  %s\n' "$t" "${execs:-?}" "${speed:-?}" "$crashes" "$status"
done
rm -rf "$BUILD/tmp"
echo "== fuzz: ${#TARGETS[@]} targets, ${SECONDS_EACH} s each, done in $((SECONDS - start)) s"
if [ ${#failed[@]} -gt 0 ]; then
  for t in "${failed[@]}"; do
    echo "--- $t"; grep -m1 -E 'ERROR: |runtime error|SUMMARY|terminate called|what\(\)' "$BUILD/logs/$t.log" || tail -5 "$BUILD/logs/$t.log"
    ls "$BUILD/artifacts/$t"
  done
  echo "fuzz: findings in ${failed[*]}: each input goes into tests/io/fuzz_regressions/<target>/ with the fix" >&2
  exit 1
fi
