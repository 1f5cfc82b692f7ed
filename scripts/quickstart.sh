#!/usr/bin/env bash
# Quick start: install the Debian packages, build memsnav (Release), and run the main job:
# `memsnav run` — the 2007 test bed's flow (calibrate gyro, calibrate accelerometers, gather, process) on the
# bundled recording, printing the final position.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/deps.sh
LAUNCHER=""; command -v ccache >/dev/null && LAUNCHER="-DCMAKE_CXX_COMPILER_LAUNCHER=ccache"
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release $LAUNCHER >/dev/null
cmake --build build/release -j "${JOBS:-$(nproc)}" --target memsnav_cli
echo "== memsnav run (bundled data)"
exec ./build/release/bin/memsnav run --runs-dir build/runs "$@"
