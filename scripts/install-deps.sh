#!/usr/bin/env bash
# Installs the Debian packages that building and testing sceto needs, if any are missing.
set -euo pipefail

# clang: the quick start compiles with clang++, which is faster at the solver's templates.
packages=(cmake make ninja-build g++ clang libeigen3-dev catch2 libbenchmark-dev libcli11-dev nlohmann-json3-dev libmujoco-dev)
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
command -v python3 >/dev/null 2>&1 || missing+=(python3)

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "Installing: ${missing[*]}"
run_as_root=()
if [ "$(id -u)" -ne 0 ]; then
  run_as_root=(sudo)
fi
"${run_as_root[@]}" apt-get update -qq
"${run_as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
