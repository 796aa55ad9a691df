#!/usr/bin/env bash
# Installs what is missing, builds sceto-plan for the paper's model and plans the paper's
# cluttered lab into out/; arguments go to sceto-plan (--force replaces an earlier run's files,
# which it otherwise refuses to overwrite).
# SCETO_QUICKSTART_BUILD_DIR chooses the build directory (default build/quickstart).
set -euo pipefail
cd "$(dirname "$0")/.."

build_dir=${SCETO_QUICKSTART_BUILD_DIR:-build/quickstart}
bash scripts/install-deps.sh
# clang++ compiles the solver's templates in about two thirds of g++'s time, and the build is most of
# the wait; a CXX of the caller's own wins.
if [ -z "${CXX:-}" ] && command -v clang++ >/dev/null 2>&1; then
  export CXX=clang++
fi
# One solver instantiation (a single integrator, 8 x 8 modes) rather than every model's, and
# nothing but the program. Ninja, unlike make, compiles the program's own sources while the
# planner library still compiles, so the two cores share the work.
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSCETO_PLANNER_MODELS=paper \
  -DSCETO_BUILD_TESTS=OFF -DSCETO_BUILD_BENCHMARKS=OFF -DSCETO_BUILD_SIMULATION=OFF
cmake --build "$build_dir" -j "$(nproc)" --target sceto-plan
"$build_dir/bin/sceto-plan" "$@"
