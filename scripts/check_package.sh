#!/usr/bin/env bash
# Builds the Debian package of a built tree (CPack, DEB generator) and checks it:
#  * dpkg-deb --info: package name, version from CMake's project(), maintainer, computed Depends;
#  * dpkg-deb --contents: the binary, data and docs under /usr;
#  * dpkg-deb -x into a temporary folder, then the extracted /usr/bin/memsnav runs from another
#    directory and finds the extracted data (the same relative lookup as an install);
#  * the recorder at boot: unit, script and the conffile /etc/memsnav/record.env, not enabled;
#  * only as root under CI (CI=true): dpkg -i, /usr/bin/memsnav run in a temporary directory,
#    systemd-analyze verify of the unit (where present), and dpkg -P afterwards (also on failure).
# Usage: scripts/check_package.sh BUILD_DIR     (prints the .deb path on success)
set -euo pipefail
build=$(cd "$1" && pwd)
src=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d "${TMPDIR:-/tmp}/memsnav-deb.XXXXXX")
installed=0
cleanup() {
  # Purge: removal alone keeps the conffile /etc/memsnav/record.env.
  if [ "$installed" = 1 ]; then dpkg -P memsnav >/dev/null || echo "check_package: dpkg -P memsnav failed" >&2; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "check_package: FAIL: $*" >&2; exit 1; }
unset MEMSNAV_DATA_DIR MEMSNAV_PROFILE_DIR MEMSNAV_REPORT_DIR
final='Final position: X = 4.4598 m, Y = 0.5242 m, heading = 89.48 deg'

version=$(sed -n 's/^project(memsnav VERSION \([0-9.]*\).*/\1/p' "$src/CMakeLists.txt")
[ -n "$version" ] || fail "no version in CMakeLists.txt project()"
(cd "$build" && cpack -G DEB > "$tmp/cpack.log" 2>&1) || { cat "$tmp/cpack.log"; fail "cpack -G DEB"; }
deb=$(ls "$build"/package/memsnav_"$version"_*.deb 2>/dev/null | head -n1)
[ -n "$deb" ] || { cat "$tmp/cpack.log"; fail "no memsnav_${version}_*.deb in $build/package"; }

info=$(dpkg-deb --info "$deb")
echo "$info" | grep -q "^ Package: memsnav$" || { echo "$info"; fail "package name"; }
echo "$info" | grep -q "^ Version: $version$" || { echo "$info"; fail "version $version"; }
echo "$info" | grep -q "^ Maintainer: ." || { echo "$info"; fail "maintainer"; }
# dpkg-shlibdeps computes these from the binary; libc and the C++ runtime are always among them.
echo "$info" | grep "^ Depends:" | grep -q "libc6" || { echo "$info"; fail "Depends (libc6)"; }
echo "$info" | grep "^ Depends:" | grep -q "libstdc++6" || { echo "$info"; fail "Depends (libstdc++6)"; }

contents=$(dpkg-deb --contents "$deb")
for f in ./usr/bin/memsnav ./usr/share/memsnav/profiles/adxl203.yaml ./usr/share/memsnav/scenarios/square.yaml \
         ./usr/share/memsnav/data/sample-run.csv ./usr/share/memsnav/data/report-2007/table05_stationary.yaml \
         ./usr/share/doc/memsnav/README.md ./usr/lib/systemd/system/memsnav-record.service \
         ./usr/libexec/memsnav/memsnav-record-boot ./etc/memsnav/record.env; do
  echo "$contents" | grep -qF " $f" || { echo "$contents"; fail "not in the package: $f"; }
done

# The recorder's settings are a conffile; the unit runs the packaged script and is not enabled by it.
dpkg-deb --info "$deb" conffiles | grep -qx /etc/memsnav/record.env || fail "conffiles: /etc/memsnav/record.env"
dpkg-deb -x "$deb" "$tmp/root"
grep -qx "ExecStart=/usr/libexec/memsnav/memsnav-record-boot" "$tmp/root/usr/lib/systemd/system/memsnav-record.service" ||
  fail "memsnav-record.service: ExecStart"
if dpkg-deb --info "$deb" postinst | grep -q "systemctl enable"; then fail "postinst enables the unit"; fi
mkdir -p "$tmp/elsewhere"
out=$(cd "$tmp/elsewhere" && "$tmp/root/usr/bin/memsnav" run 2>&1) || { echo "$out"; fail "extracted memsnav run"; }
echo "$out" | grep -qF "$final" || { echo "$out"; fail "extracted memsnav run: final position"; }

if [ "${CI:-}" = true ] && [ "$(id -u)" -eq 0 ]; then
  dpkg -i "$deb" > "$tmp/dpkg.log" 2>&1 || { cat "$tmp/dpkg.log"; fail "dpkg -i"; }
  installed=1
  mkdir -p "$tmp/ci-run"
  out=$(cd "$tmp/ci-run" && /usr/bin/memsnav run 2>&1) || { echo "$out"; fail "/usr/bin/memsnav run"; }
  echo "$out" | grep -qF "$final" || { echo "$out"; fail "/usr/bin/memsnav run: final position"; }
  if command -v systemd-analyze >/dev/null; then
    systemd-analyze verify /usr/lib/systemd/system/memsnav-record.service > "$tmp/verify.log" 2>&1 ||
      { cat "$tmp/verify.log"; fail "systemd-analyze verify memsnav-record.service"; }
  fi
  echo "check_package: dpkg -i / run / dpkg -P OK"
else
  echo "check_package: dpkg -i skipped (only as root with CI=true)"
fi
echo "check_package: OK $deb"
echo "$info" | grep "^ Depends:"
