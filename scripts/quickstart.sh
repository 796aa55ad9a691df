#!/usr/bin/env bash
# Installs what is missing, builds sceto-plan and plans the paper's cluttered lab into out/
# (overwriting an earlier run's files); arguments go to sceto-plan.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/install-deps.sh
cmake -S . -B build/release -DCMAKE_BUILD_TYPE=Release
cmake --build build/release -j "$(nproc)" --target sceto-plan
build/release/bin/sceto-plan --force "$@"
