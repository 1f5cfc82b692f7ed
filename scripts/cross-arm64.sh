#!/usr/bin/env bash
# Cross-builds memsnav for 64-bit ARM (Raspberry Pi-class boards, Debian / Raspberry Pi OS 12 arm64) on a
# Debian 12 amd64 machine, runs the test executables under qemu-user and builds the arm64 .deb.
#  1. packages (as root, or through sudo): `dpkg --add-architecture arm64`, crossbuild-essential-arm64,
#     qemu-user, and the arm64 (:arm64) development packages of every library memsnav links; the
#     header-only ones (Eigen, CLI11, nlohmann-json, fast_float) are architecture-independent and come
#     from scripts/deps.sh. Two -dev packages cannot be installed for two architectures at once
#     (libyaml-cpp-dev, and libhdf5-dev under libmatio-dev: Debian ships them without Multi-Arch: same,
#     so installing the arm64 one would remove the native one). Their arm64 runtime libraries are
#     installed; the -dev packages are fetched with `apt-get download` and unpacked into
#     build/arm64-unpacked (never into /usr), which cmake/toolchain-aarch64.cmake searches first.
#  2. configure build/arm64 with cmake/toolchain-aarch64.cmake (Release, warnings as errors, no
#     benchmarks, no fuzzers), build memsnav and the core and io test executables (all test executables
#     with --all);
#  3. run the tests of the built executables with ctest; every test runs under qemu-aarch64 (the
#     toolchain's CMAKE_CROSSCOMPILING_EMULATOR), and so does every program the tests start (memsnav,
#     memsnav-mcu-sim: through the wrappers in bin/emulated, no binfmt handler needed); the tests
#     labelled emulator_slow run last, in a pass of their own with a longer timeout;
#  4. build the arm64 .deb with CPack (Depends computed by dpkg-shlibdeps from the arm64 libraries);
#  5. print a summary: tests passed/failed/not run per executable, time taken, the .deb and its Depends.
# Usage: scripts/cross-arm64.sh [--all] [--no-install] [--no-test] [--skip-slow]
#   --skip-slow: do not run the tests labelled emulator_slow (the slowest under the emulator); they
#   are listed and counted as not run.
#   env: JOBS (default 2), MEMSNAV_ARM64_BUILD (default build/arm64), CTEST_SLOW_TIMEOUT (s per
#   emulator_slow test, default 1800; every other test has the 600 s its discovery sets)
# Not part of CI (it installs ~200 packages and runs every test under an emulator).
set -euo pipefail
caller=$(pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
cd "$src"
build=${MEMSNAV_ARM64_BUILD:-$src/build/arm64}
# A relative folder is the caller's (the steps below run in other folders and write logs into it).
case $build in /*) ;; *) build=$caller/$build ;; esac
unpacked=$build-unpacked
JOBS=${JOBS:-2}
CTEST_SLOW_TIMEOUT=${CTEST_SLOW_TIMEOUT:-1800}
triplet=aarch64-linux-gnu
all=0; install=1; run_tests=1; skip_slow=0
for a in "$@"; do
  case "$a" in
    --all) all=1 ;;
    --no-install) install=0 ;;
    --no-test) run_tests=0 ;;
    --skip-slow) skip_slow=1 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "cross-arm64: unknown option $a (see --help)" >&2; exit 64 ;;
  esac
done
start=$SECONDS
step() { echo "== cross-arm64 [$((SECONDS - start)) s] $*"; }
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"

# Host tools (run on the build machine) and the arm64 libraries memsnav links, installed side by side.
HOST_PKGS=(crossbuild-essential-arm64 qemu-user dpkg-dev cmake ninja-build pkg-config)
ARM64_PKGS=(libfmt-dev libfftw3-dev liblzma-dev libboost-dev zlib1g-dev libgtest-dev libgmock-dev
            libsqlite3-dev libserialport-dev libiio-dev libgpiod-dev libmosquitto-dev libcpp-httplib-dev
            libssl-dev
            # runtime libraries of the -dev packages that are unpacked instead (see UNPACK_PKGS)
            libyaml-cpp0.7 libmatio11)
# -dev packages that cannot be co-installed with their amd64 version, and the runtime packages whose
# files their .so links and CMake/pkg-config files point at.
UNPACK_PKGS=(libyaml-cpp-dev libyaml-cpp0.7 libmatio-dev libmatio11 libhdf5-dev libhdf5-103-1)

install_packages() {
  step "packages"
  ./scripts/deps.sh  # the native build's packages: the header-only libraries and the build tools
  local fresh=0
  if ! dpkg --print-foreign-architectures | grep -qx arm64; then
    $SUDO dpkg --add-architecture arm64
    fresh=1
  fi
  local want=("${HOST_PKGS[@]}") missing=() p
  for p in "${ARM64_PKGS[@]}"; do want+=("$p:arm64"); done
  for p in "${want[@]}"; do
    [ "$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null)" = installed ] || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "installing: ${missing[*]}"
    if [ $fresh = 1 ] || ! apt-cache show libc6:arm64 >/dev/null 2>&1; then $SUDO apt-get update -qq; fi
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
  else
    echo "all ${#want[@]} packages present"
  fi
}

# Unpacks the arm64 versions of UNPACK_PKGS (the versions apt would install) into $unpacked and points
# their pkg-config files there; redone only when a version changes.
unpack_packages() {
  step "unpack ${UNPACK_PKGS[*]} (arm64) into $unpacked"
  local versions="" p v
  for p in "${UNPACK_PKGS[@]}"; do
    v=$(apt-cache policy "$p:arm64" | sed -n 's/^ *Candidate: //p')
    if [ -z "$v" ] || [ "$v" = "(none)" ]; then echo "cross-arm64: no arm64 candidate for $p" >&2; exit 1; fi
    versions+="$p=$v "
  done
  if [ -f "$unpacked/.versions" ] && [ "$(cat "$unpacked/.versions")" = "$versions" ]; then
    echo "up to date"; return
  fi
  rm -rf "$unpacked" "$unpacked.debs"
  mkdir -p "$unpacked" "$unpacked.debs"
  # apt's download sandbox user must be able to write there.
  if id _apt >/dev/null 2>&1 && [ "$(id -u)" -eq 0 ]; then chown _apt "$unpacked.debs"; fi
  local specs=()
  for p in "${UNPACK_PKGS[@]}"; do
    v=$(apt-cache policy "$p:arm64" | sed -n 's/^ *Candidate: //p')
    specs+=("$p:arm64=$v")
  done
  (cd "$unpacked.debs" && apt-get download -qq "${specs[@]}")
  for d in "$unpacked.debs"/*.deb; do dpkg-deb -x "$d" "$unpacked"; done
  rm -rf "$unpacked.debs"
  # pkg-config files say prefix=/usr and name /usr paths in Libs/Cflags: point them at the unpacked tree.
  local pc
  for pc in "$unpacked/usr/lib/$triplet/pkgconfig"/*.pc; do
    sed -i -e "s#=/usr\\b#=$unpacked/usr#" -e "s# -\\([LI]\\)/usr/# -\\1$unpacked/usr/#g" "$pc"
  done
  echo "$versions" > "$unpacked/.versions"
}

configure_and_build() {
  step "configure $build"
  local launcher=()
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$src}
  cmake -S . -B "$build" -G Ninja -DCMAKE_TOOLCHAIN_FILE="$src/cmake/toolchain-aarch64.cmake" \
        -DMEMSNAV_ARM64_UNPACKED="$unpacked" -DCMAKE_BUILD_TYPE=Release -DMEMSNAV_WARNINGS_AS_ERRORS=ON \
        -DMEMSNAV_BUILD_BENCH=OFF -DMEMSNAV_FUZZ=OFF "${launcher[@]}" > "$build.configure.log" 2>&1 \
    || { cat "$build.configure.log"; echo "cross-arm64: configure failed" >&2; exit 1; }
  grep -E '^-- (The CXX compiler|Found|Checking for module)' "$build.configure.log" || true
  local targets=(memsnav_cli memsnav_tests_core memsnav_tests_io)
  step "build ${targets[*]} (-j$JOBS)"
  cmake --build "$build" -j "$JOBS" --target "${targets[@]}"
  if [ $all = 1 ]; then
    step "build everything else (-j$JOBS, keep going)"
    cmake --build "$build" -j "$JOBS" -- -k 0 || echo "cross-arm64: some targets failed to build (see above)"
  fi
  file "$build/bin/memsnav"
}

run_ctest() {
  step "tests under $(grep -o 'qemu-aarch64[^"]*' "$build/CMakeCache.txt" | head -n1)"
  # Only GoogleTest tests of built executables: the checks on the tree (structure), on the installed
  # tool (install) and the format matrix walk (cli) run the native build's tools, and a test executable
  # that was not built has a placeholder <target>_NOT_BUILT. The tests labelled emulator_slow
  # (tests/CMakeLists.txt) run in a second pass with a longer timeout, or not at all with --skip-slow.
  local rc=0 slow_rc=0
  rm -f "$build"/ctest-junit*.xml "$build/ctest-slow.log" "$build/ctest-not-run.txt"
  (cd "$build" && ctest -j "$JOBS" --output-on-failure \
      -LE '^(structure|install|cli|emulator_slow)$' -E '_NOT_BUILT$' --output-junit "$build/ctest-junit.xml" \
      > "$build/ctest.log" 2>&1) || rc=$?
  grep -E '^[0-9]+% tests passed|tests failed|\*\*\*|Failed|Total Test time' "$build/ctest.log" | tail -n 40 || true
  echo "(full log: $build/ctest.log)"
  if [ $skip_slow = 1 ]; then
    (cd "$build" && ctest -N -L '^emulator_slow$' -E '_NOT_BUILT$') \
      | sed -n 's/^ *Test *#[0-9]*: //p' > "$build/ctest-not-run.txt"
    echo "not run (--skip-slow, label emulator_slow): $(tr '\n' ' ' < "$build/ctest-not-run.txt")"
  else
    step "tests labelled emulator_slow (timeout $CTEST_SLOW_TIMEOUT s each)"
    (cd "$build" && MEMSNAV_EMULATOR_SLOW_TIMEOUT=$CTEST_SLOW_TIMEOUT ctest -j "$JOBS" --output-on-failure \
        -L '^emulator_slow$' -E '_NOT_BUILT$' --output-junit "$build/ctest-junit-slow.xml" \
        > "$build/ctest-slow.log" 2>&1) || slow_rc=$?
    grep -E '^ *[0-9]+/[0-9]+ Test|^[0-9]+% tests passed|Total Test time' "$build/ctest-slow.log" || true
    echo "(full log: $build/ctest-slow.log)"
  fi
  # Per executable: the discovery files name each executable's tests.
  /usr/bin/python3 - "$build" <<'EOF'
import glob, os, re, sys, xml.etree.ElementTree as ET
build = sys.argv[1]
owner = {}
for f in glob.glob(os.path.join(build, "tests", "memsnav_tests_*_tests.cmake")):
    exe = re.sub(r"\[\d+\]_tests\.cmake$", "", os.path.basename(f))
    for name in re.findall(r"add_test\(\s*\[=\[(.*?)\]=\]", open(f).read()):
        owner[name] = exe
counts, failed_names = {}, []
for junit in sorted(glob.glob(os.path.join(build, "ctest-junit*.xml"))):
    for tc in ET.parse(junit).getroot().iter("testcase"):
        exe = owner.get(tc.get("name"), "other")
        st = tc.get("status", "")
        failed = tc.find("failure") is not None or tc.find("error") is not None or st == "fail"
        skipped = tc.find("skipped") is not None or st in ("notrun", "disabled")
        c = counts.setdefault(exe, [0, 0, 0])
        c[1 if failed else 2 if skipped else 0] += 1
        if failed:
            failed_names.append(tc.get("name"))
not_run = os.path.join(build, "ctest-not-run.txt")
if os.path.exists(not_run):
    for name in open(not_run).read().split():
        counts.setdefault(owner.get(name, "other"), [0, 0, 0])[2] += 1
for exe in sorted(counts):
    p, f, s = counts[exe]
    print(f"  {exe:28s} {p:5d} passed {f:4d} failed {s:4d} not run")
tot = [sum(c[i] for c in counts.values()) for i in range(3)]
print(f"  {'total':28s} {tot[0]:5d} passed {tot[1]:4d} failed {tot[2]:4d} not run")
for name in failed_names:
    print(f"  failed: {name}")
with open(os.path.join(build, "ctest-summary.txt"), "w") as out:
    out.write(f"{tot[0]} passed, {tot[1]} failed, {tot[2]} not run\n")
EOF
  [ $rc -ne 0 ] && return $rc
  return $slow_rc
}

package() {
  step "package (CPack DEB)"
  rm -f "$build"/package/memsnav_*_arm64.deb
  # dpkg-shlibdeps looks the arm64 libraries up for the host architecture it is told.
  (cd "$build" && DEB_HOST_ARCH=arm64 cpack -G DEB > "$build/cpack.log" 2>&1) \
    || { cat "$build/cpack.log"; echo "cross-arm64: cpack failed" >&2; exit 1; }
  deb=$(find "$build/package" -maxdepth 1 -name 'memsnav_*_arm64.deb' 2>/dev/null | head -n1)
  [ -n "$deb" ] || { cat "$build/cpack.log"; echo "cross-arm64: no arm64 .deb in $build/package" >&2; exit 1; }
}

[ $install = 1 ] && install_packages
unpack_packages
configure_and_build
test_rc=0; summary="tests not run (--no-test)"
if [ $run_tests = 1 ]; then
  run_ctest || test_rc=$?
  summary=$(cat "$build/ctest-summary.txt" 2>/dev/null || echo "no test summary")
fi
deb=""
package

step "summary"
echo "arm64 binary : $build/bin/memsnav ($(file -b "$build/bin/memsnav" | cut -d, -f1-2))"
echo "tests (qemu) : $summary"
echo "time         : $((SECONDS - start)) s"
echo "package      : $deb"
dpkg-deb --field "$deb" Package Version Architecture Installed-Size Depends | sed 's/^/  /'
exit $test_rc
