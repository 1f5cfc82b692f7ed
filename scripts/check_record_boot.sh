#!/usr/bin/env bash
# Runs the installed recorder-at-boot the way memsnav-record.service runs it, with a real `memsnav record`:
# the command from the unit's ExecStart, a clean environment filled from an EnvironmentFile (systemd's
# KEY=VALUE lines, no shell), SIGTERM to stop (the unit's KillSignal), and the exit statuses the unit's
# restart policy relies on (64 = a bad setting, not restarted: RestartPreventExitStatus). systemd itself
# is not PID 1 in the test containers, so this is the closest honest run of the unit there.
# Usage: scripts/check_record_boot.sh PREFIX   (called by scripts/check_install.sh)
set -euo pipefail
prefix=$(cd "$1" && pwd)
unit=$prefix/lib/systemd/system/memsnav-record.service
exe=$prefix/bin/memsnav
tmp=$(mktemp -d "${TMPDIR:-/tmp}/memsnav-boot.XXXXXX")
pid=""
cleanup() {
  if [ -n "$pid" ]; then kill -KILL "$pid" 2>/dev/null; wait "$pid" 2>/dev/null || true; fi
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "check_record_boot: FAIL: $*" >&2; exit 1; }

start=$(sed -n 's/^ExecStart=//p' "$unit")
[ -x "$start" ] || fail "$unit: ExecStart '$start' is not an executable"
grep -qx "RestartPreventExitStatus=64" "$unit" || fail "$unit: RestartPreventExitStatus=64 missing"
grep -qx "KillSignal=SIGTERM" "$unit" || fail "$unit: KillSignal=SIGTERM missing"

# The shipped settings file must be plain KEY=VALUE lines (systemd reads it; the script may source it):
# no quotes, no shell expansions, so that both readers see the same values.
envfile=$prefix/etc/memsnav/record.env
if grep -vE '^(#.*|[A-Z_][A-Z0-9_]*=[^"'"'"'$`\\]*|)$' "$envfile" | grep -q .; then
  grep -vnE '^(#.*|[A-Z_][A-Z0-9_]*=[^"'"'"'$`\\]*|)$' "$envfile"
  fail "$envfile: a line systemd and sh would read differently"
fi

# The environment ExecStart gets: only PATH and the KEY=VALUE lines of the file $1 (as systemd's
# EnvironmentFile gives them), into the array unit_env. MEMSNAV_RECORD_ENV points at a file that does not
# exist so the script cannot fall back to /etc (an installed package's settings).
load_env() {
  unit_env=(PATH=/usr/bin:/bin MEMSNAV_RECORD_ENV="$tmp/absent.env")
  while IFS= read -r line; do
    case "$line" in ''|'#'*) ;; *) unit_env+=("$line") ;; esac
  done < "$1"
}
as_unit() { load_env "$1"; env -i "${unit_env[@]}" "$start"; }

runs=$tmp/runs
# 1. A whole run: Start at once (controls none), a simulated walk as fast as it computes, a fixed
#    duration; then a second start right after gets a run of its own (a new name, the first one kept).
cat > "$tmp/a.env" <<EOF
MEMSNAV_SOURCE=sim:square
MEMSNAV_CONTROLS=none
MEMSNAV_RUNS_DIR=$runs
MEMSNAV_MIN_FREE_MB=1
MEMSNAV_RECORD_ARGS=--fast --duration 30
EOF
for n in 1 2; do
  as_unit "$tmp/a.env" > "$tmp/a$n.log" 2>&1 || { cat "$tmp/a$n.log"; fail "run $n: exit $?"; }
done
mapfile -t dbs < <(find "$runs" -maxdepth 1 -name '*.db' | sort)
[ "${#dbs[@]}" -eq 2 ] || { ls -la "$runs"; fail "two starts: ${#dbs[@]} run files, expected 2"; }
for db in "${dbs[@]}"; do
  [[ $(basename "$db") =~ ^[0-9]{8}T[0-9]{6}Z(-[0-9]+)?\.db$ ]] || fail "$db: not named by its UTC start time"
  v=$("$exe" verify --json "$db") || { echo "$v"; fail "$db: memsnav verify"; }
  /usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); sys.exit(0 if d["ok"] and d["complete"] and d["samples"] > 100 else 1)' <<<"$v" ||
    { echo "$v"; fail "$db: not a complete run with samples"; }
done

# 2. Stopped by systemd (systemctl stop, shutdown): SIGTERM while recording in real time; the run is
#    closed cleanly (complete) and the exit status is 0, which Restart=always follows with a new run.
cat > "$tmp/b.env" <<EOF
MEMSNAV_SOURCE=sim:stationary
MEMSNAV_CONTROLS=none
MEMSNAV_RUNS_DIR=$tmp/runs-b
MEMSNAV_RECORD_ARGS=--rate 50 --points 5
EOF
load_env "$tmp/b.env"
# env and the script exec, so $! is the recorder itself, as the unit's main process is.
env -i "${unit_env[@]}" "$start" > "$tmp/b.log" 2>&1 &
pid=$!
db=""
for _ in $(seq 1 200); do  # up to 20 s for the run to be created and hold samples
  db=$(find "$tmp/runs-b" -maxdepth 1 -name '*.db' 2>/dev/null | head -n 1 || true)
  if [ -n "$db" ] && "$exe" verify --json "$db" 2>/dev/null |
       /usr/bin/python3 -c 'import json,sys; sys.exit(0 if json.load(sys.stdin)["samples"] >= 20 else 1)' 2>/dev/null; then
    break
  fi
  sleep 0.1
done
[ -n "$db" ] || { cat "$tmp/b.log"; fail "SIGTERM: no run was created"; }
kill -TERM "$pid"
rc=0; wait "$pid" || rc=$?
pid=""
[ "$rc" -eq 0 ] || { cat "$tmp/b.log"; fail "SIGTERM: exit $rc, expected 0"; }
v=$("$exe" verify --json "$db") || { echo "$v"; fail "SIGTERM: $db does not verify"; }
/usr/bin/python3 -c 'import json,sys; d=json.load(sys.stdin); sys.exit(0 if d["ok"] and d["complete"] else 1)' <<<"$v" ||
  { echo "$v"; fail "SIGTERM: $db is not a complete run"; }

# 3. The exit statuses of the unit's restart policy.
expect_exit() {  # expect_exit STATUS ENVFILE WHAT
  local rc=0
  as_unit "$2" > "$tmp/e.log" 2>&1 || rc=$?
  [ "$rc" -eq "$1" ] || { cat "$tmp/e.log"; fail "$3: exit $rc, expected $1"; }
  grep -q "memsnav-record-boot: " "$tmp/e.log" || { cat "$tmp/e.log"; fail "$3: no message saying why"; }
}
printf 'MEMSNAV_CONTROLS=none\nMEMSNAV_RUNS_DIR=%s\n' "$runs" > "$tmp/c1.env"
expect_exit 64 "$tmp/c1.env" "no MEMSNAV_SOURCE"
printf 'MEMSNAV_SOURCE=sim:square\nMEMSNAV_RUNS_DIR=%s\nMEMSNAV_MIN_FREE_MB=lots\n' "$runs" > "$tmp/c2.env"
expect_exit 64 "$tmp/c2.env" "MEMSNAV_MIN_FREE_MB not a number"
touch "$tmp/a-file"
printf 'MEMSNAV_SOURCE=sim:square\nMEMSNAV_RUNS_DIR=%s\n' "$tmp/a-file/runs" > "$tmp/c3.env"
expect_exit 73 "$tmp/c3.env" "runs folder cannot be created"
printf 'MEMSNAV_SOURCE=sim:square\nMEMSNAV_RUNS_DIR=%s\nMEMSNAV_MIN_FREE_MB=999999999\n' "$runs" > "$tmp/c4.env"
expect_exit 75 "$tmp/c4.env" "file system nearly full"
[ "$(find "$runs" -maxdepth 1 -name '*.db' | wc -l)" -eq 2 ] || fail "a refused start left a run file behind"
printf 'MEMSNAV_SOURCE=nosuch:thing\nMEMSNAV_CONTROLS=none\nMEMSNAV_RUNS_DIR=%s\n' "$tmp/runs-d" > "$tmp/c5.env"
rc=0; as_unit "$tmp/c5.env" > "$tmp/e.log" 2>&1 || rc=$?
[ "$rc" -eq 2 ] || { cat "$tmp/e.log"; fail "unknown source: exit $rc, expected 2 (retried by the unit)"; }
[ -z "$(find "$tmp/runs-d" -maxdepth 1 -name '*.db*' 2>/dev/null || true)" ] || fail "a source that failed to open left a run file"
echo "check_record_boot: OK (ExecStart $start; two runs, SIGTERM, exit statuses 64/73/75)"
