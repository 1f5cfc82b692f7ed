#!/usr/bin/env bash
# Installs a built tree into a temporary prefix and checks that the installed tool works from any
# directory, finding its data relative to its own location (no source path compiled in).
# Usage: scripts/check_install.sh BUILD_DIR [--no-source-path SOURCE_DIR]
#   --no-source-path: also check that the installed binary does not contain SOURCE_DIR
#                     (skipped for sanitizer builds, whose checks embed source file names).
# Run by CTest as install.run_from_any_directory.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$(cd "$1" && pwd); shift
src_dir=""
if [ "${1:-}" = --no-source-path ]; then src_dir=$2; fi

tmp=$(mktemp -d "${TMPDIR:-/tmp}/memsnav-install.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
fail() { echo "check_install: FAIL: $*" >&2; exit 1; }
# The tool's own overrides must not leak in from the caller's environment.
unset MEMSNAV_DATA_DIR MEMSNAV_PROFILE_DIR MEMSNAV_REPORT_DIR

prefix=$tmp/prefix
"${CMAKE:-cmake}" --install "$build" --prefix "$prefix" > "$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
for f in bin/memsnav share/memsnav/profiles/adxl203.yaml share/memsnav/scenarios/square.yaml \
         share/memsnav/data/sample-run.csv share/memsnav/data/report-2007/table05_stationary.yaml \
         share/doc/memsnav/README.md share/doc/memsnav/run.md; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
# The recorder at boot (cmake/memsnav_board.cmake): everything under the prefix, its unit naming the
# prefix's script, its settings in PREFIX/etc (only a /usr install, i.e. the .deb, uses /etc).
[ -x "$prefix/libexec/memsnav/memsnav-record-boot" ] || fail "not installed: libexec/memsnav/memsnav-record-boot"
[ -f "$prefix/etc/memsnav/record.env" ] || fail "not installed: etc/memsnav/record.env"
grep -qx "ExecStart=$prefix/libexec/memsnav/memsnav-record-boot" "$prefix/lib/systemd/system/memsnav-record.service" ||
  fail "lib/systemd/system/memsnav-record.service: missing, or ExecStart does not name the prefix's script"
if [ -n "$src_dir" ] && grep -qaF "$src_dir" "$prefix/bin/memsnav"; then
  fail "the installed binary contains the source path $src_dir"
fi

# Every command runs in a fresh directory that is neither the source, the build nor the prefix.
work=$tmp/elsewhere
mkdir -p "$work"
cd "$work"
exe=$prefix/bin/memsnav

out=$("$exe" run 2>&1) || { echo "$out"; fail "memsnav run"; }
# The bundled recording's final position (README quick start; pinned against an independent
# computation by tests/run).
echo "$out" | grep -q "Final position: X = 4.4598 m, Y = 0.5242 m, heading = 89.48 deg" ||
  { echo "$out"; fail "memsnav run: final position"; }
[ -d "$work/runs" ] || fail "memsnav run: no run folder under ./runs"

out=$("$exe" experiment stationary --runs 2 2>&1) || { echo "$out"; fail "memsnav experiment"; }
# The title is read from the installed report table, so this shows the tables were found.
title=$(sed -n 's/^title: "\(.*\)"$/\1/p' "$prefix/share/memsnav/data/report-2007/table05_stationary.yaml")
[ -n "$title" ] || fail "no title in the installed table05_stationary.yaml"
echo "$out" | grep -qF "$title" || { echo "$out"; fail "memsnav experiment: report table '$title' not shown"; }

out=$("$exe" profile show adxl203 2>&1) || { echo "$out"; fail "memsnav profile show"; }
echo "$out" | grep -qF "$prefix/share/memsnav/profiles/adxl203.yaml" ||
  { echo "$out"; fail "memsnav profile show: not read from the prefix"; }
out=$("$exe" profile list 2>&1) || { echo "$out"; fail "memsnav profile list"; }
echo "$out" | grep -q "testbed-2007" || { echo "$out"; fail "memsnav profile list: bundled profiles missing"; }

out=$("$exe" info 2>&1) || fail "memsnav info"
echo "$out" | grep -qF "data: $prefix/share/memsnav" || { echo "$out"; fail "memsnav info: data folder"; }

# A binary with no data next to it: a clear error naming where it looked (exit 2), and the
# MEMSNAV_DATA_DIR override.
mkdir -p "$tmp/lonely/bin"
cp "$exe" "$tmp/lonely/bin/memsnav"
set +e
out=$("$tmp/lonely/bin/memsnav" run 2>&1); rc=$?
set -e
[ "$rc" -eq 2 ] || { echo "$out"; fail "no data: exit $rc, expected 2"; }
echo "$out" | grep -qF "$tmp/lonely/share/memsnav" || { echo "$out"; fail "no data: the error does not name where it looked"; }
echo "$out" | grep -q "MEMSNAV_DATA_DIR" || { echo "$out"; fail "no data: the error does not name MEMSNAV_DATA_DIR"; }
out=$(MEMSNAV_DATA_DIR=$prefix/share/memsnav "$tmp/lonely/bin/memsnav" run 2>&1) || { echo "$out"; fail "MEMSNAV_DATA_DIR run"; }
echo "$out" | grep -q "Final position: X = 4.4598 m" || { echo "$out"; fail "MEMSNAV_DATA_DIR: final position"; }
set +e
out=$(MEMSNAV_DATA_DIR=$tmp/nowhere "$exe" profile list 2>&1); rc=$?
set -e
[ "$rc" -eq 2 ] && echo "$out" | grep -qF "$tmp/nowhere" || { echo "$out"; fail "bad MEMSNAV_DATA_DIR: exit $rc"; }

# The recorder at boot, run as its systemd unit runs it, with a real `memsnav record`.
"$here/check_record_boot.sh" "$prefix" || fail "the recorder at boot (scripts/check_record_boot.sh)"

echo "check_install: OK (prefix $prefix, run from $work)"
