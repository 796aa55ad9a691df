#!/usr/bin/env bash
# Installs what is missing, builds sceto's programs and runs the main one.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release
cmake --build build/release -j "$(nproc)" --target sceto-plan
build/release/bin/sceto-plan "$@"
