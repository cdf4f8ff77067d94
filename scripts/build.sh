#!/usr/bin/env bash
# Configures and builds with CMake + Ninja. Usage: scripts/build.sh [--sanitize] [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
SANITIZE=OFF
BUILD_DIR=""
for a in "$@"; do
  case "$a" in
    --sanitize) SANITIZE=ON ;;
    *) BUILD_DIR="$a" ;;
  esac
done
if [ -z "$BUILD_DIR" ]; then
  if [ "$SANITIZE" = ON ]; then BUILD_DIR=build-sanitize; else BUILD_DIR=build; fi
fi
BUILD_TYPE=Release
[ "$SANITIZE" = ON ] && BUILD_TYPE=RelWithDebInfo
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE="$BUILD_TYPE" \
  -DDMOE_SANITIZE="$SANITIZE" -DDMOE_WERROR=ON >/dev/null
cmake --build "$BUILD_DIR" -j "$(nproc)"
echo "$BUILD_DIR"
