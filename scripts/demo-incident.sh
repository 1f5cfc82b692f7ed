#!/usr/bin/env bash
# One machine, the whole incident (docs/telemetry.md): a mosquitto broker on loopback with a password per
# unit and the per-unit ACL, `memsnav serve` (the command post: incident store + web page), and three
# simulated units `memsnav record --source sim:SCENARIO --publish ...` walking in real time.
# Prints the page's address and its login; Ctrl-C stops everything (the runs and the incident store stay).
# Usage: scripts/demo-incident.sh [DIR]   (default build/demo-incident; env: MQTT_PORT=18830 HTTP_PORT=8080,
#        UNITS="E1 E2 E3", SCENARIOS="walk square-turning square", DURATION=600 s of data per unit)
# Needs a built tree (scripts/quickstart.sh) and the mosquitto package (scripts/deps.sh installs it).
set -euo pipefail
cd "$(dirname "$0")/.."
MEMSNAV=${MEMSNAV:-$PWD/build/release/bin/memsnav}
DIR=${1:-build/demo-incident}
MQTT_PORT=${MQTT_PORT:-18830}
HTTP_PORT=${HTTP_PORT:-8080}
UNITS=(${UNITS:-E1 E2 E3})
SCENARIOS=(${SCENARIOS:-walk square-turning square})
DURATION=${DURATION:-600}
INCIDENT=demo
[ -x "$MEMSNAV" ] || { echo "demo: $MEMSNAV not built (run scripts/quickstart.sh first)" >&2; exit 1; }
command -v mosquitto >/dev/null || { echo "demo: mosquitto not installed (scripts/deps.sh)" >&2; exit 1; }
mkdir -p "$DIR"
DIR=$(cd "$DIR" && pwd)
stamp=$(date -u +%Y%m%dT%H%M%SZ)

# Passwords: random per unit, the command post's login, and the incident commander's web login.
pw() { head -c 12 /dev/urandom | od -An -tx1 | tr -d ' \n'; }
: >"$DIR/passwd"
for u in command-post "${UNITS[@]}"; do
  p=$(pw); printf '%s\n' "$p" >"$DIR/$u.pw"; chmod 600 "$DIR/$u.pw"
  mosquitto_passwd -b "$DIR/passwd" "$u" "$p"
done
cat >"$DIR/acl" <<EOF
# a unit writes only under its own name and reads only its own resend requests; the command post reads
# everything and asks units to resend (docs/telemetry.md)
pattern write memsnav/v1/+/%u/#
pattern read memsnav/v1/+/%u/resend
user command-post
topic read memsnav/v1/#
topic write memsnav/v1/+/+/resend
EOF
cat >"$DIR/mosquitto.conf" <<EOF
listener $MQTT_PORT 127.0.0.1
allow_anonymous false
password_file $DIR/passwd
acl_file $DIR/acl
persistence true
persistence_location $DIR/
log_dest file $DIR/mosquitto.log
EOF
[ "$(id -u)" -eq 0 ] && echo "user root" >>"$DIR/mosquitto.conf"
chief=$(pw)
rm -f "$DIR/incident.db.users"
printf '%s\n' "$chief" | "$MEMSNAV" user-add "$DIR/incident.db.users" chief --iterations 20000 >/dev/null

# Every child in its own session: a Ctrl-C on the terminal reaches only this script, which then asks each
# child once to stop (SIGTERM: the recorders close their runs complete; a second signal would abort them).
pids=()
stop_all() {
  trap - INT TERM EXIT
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  echo "demo: stopped; runs and the incident store are in $DIR"
}
trap stop_all INT TERM EXIT

setsid mosquitto -c "$DIR/mosquitto.conf" & pids+=($!)
for _ in $(seq 50); do (exec 3<>"/dev/tcp/127.0.0.1/$MQTT_PORT") 2>/dev/null && break; sleep 0.1; done
setsid "$MEMSNAV" serve --broker "mqtt://127.0.0.1:$MQTT_PORT" --mqtt-password-file "$DIR/command-post.pw" \
  --db "$DIR/incident.db" --incident "$INCIDENT" --http "127.0.0.1:$HTTP_PORT" >"$DIR/serve.log" 2>&1 & pids+=($!)
i=0
for u in "${UNITS[@]}"; do
  sc=${SCENARIOS[$((i % ${#SCENARIOS[@]}))]}
  setsid "$MEMSNAV" record --source "sim:$sc" --seed $((i + 1)) --duration "$DURATION" --mode standalone --method planar \
    --out "$DIR/$u-$stamp.db" --publish "mqtt://127.0.0.1:$MQTT_PORT" --unit "$u" --incident "$INCIDENT" \
    --mqtt-password-file "$DIR/$u.pw" >"$DIR/$u.log" 2>&1 & pids+=($!)
  i=$((i + 1))
done
echo "demo: broker mqtt://127.0.0.1:$MQTT_PORT, units ${UNITS[*]} (sim: ${SCENARIOS[*]}), incident '$INCIDENT'"
echo "demo: open http://127.0.0.1:$HTTP_PORT/ and log in as chief, password $chief"
echo "demo: logs and runs in $DIR; Ctrl-C stops everything"
wait "${pids[1]}"
