#!/usr/bin/env bash
# Installs the Debian 12 packages memsnav needs to build, test and draw figures.
set -euo pipefail
# libmatio-dev: MATLAB v5 .mat files (PyShoe). dpkg-dev: dpkg-shlibdeps computes the .deb's Depends (CPack);
# python3: scripts/check_structure.py; clang + libclang-rt-14-dev (libFuzzer and the sanitizer runtimes) +
# xz-utils: scripts/fuzz.sh.
# libserialport-dev: the serial: source; socat: the pty pair of its end-to-end tests (tests/io/test_serial*.cpp).
PKGS=(build-essential cmake ninja-build pkg-config ccache dpkg-dev python3
      libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev
      libfftw3-dev liblzma-dev libfast-float-dev libboost-dev libmatio-dev libgtest-dev libgmock-dev libbenchmark-dev gnuplot-nox python3-numpy
      clang libclang-rt-14-dev xz-utils
      libiio-dev    # iio:DEVICE sources through libiio 0.24 (src/io/devices/iio_libiio.cpp)
      libgpiod-dev  # gpio:CHIP:... buttons and LEDs through libgpiod v1.6 (src/io/devices/gpiod_chip.cpp)
      libserialport-dev socat  # serial:PORT source (libserialport) and its pty-pair tests (socat)
      libsqlite3-dev  # the run store and the incident store (src/io/run_store*.cpp, incident_store.cpp)
      # Incident telemetry and `memsnav serve` (docs/telemetry.md): the MQTT client library and the broker the
      # tests start (+ mosquitto_passwd), cpp-httplib + OpenSSL for HTTP(S) and PBKDF2 password hashes.
      mosquitto libmosquitto-dev libcpp-httplib-dev libssl-dev
      openssl  # the self-signed certificate of the TLS tests (tests/support/mosquitto_broker.hpp: openssl req)
      # The web page's browser test (tests/incident/test_web_page.cpp, label long): headless Chromium via WebDriver.
      chromium chromium-driver
      )
missing=()
# The native (or architecture-independent) instance must be installed: with a second architecture
# (scripts/cross-arm64.sh adds arm64) `dpkg -s NAME` is ambiguous for libraries installed for both.
native=$(dpkg --print-architecture)
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${db:Status-Status} ${Architecture}\n' "$p" 2>/dev/null | grep -Eqx "installed ($native|all)" ||
    missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then echo "deps: all ${#PKGS[@]} Debian packages present"; exit 0; fi
SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
