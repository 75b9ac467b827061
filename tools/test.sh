#!/usr/bin/env bash
# The test suite: format check, then configure + build + ctest for the release preset (g++),
# the sanitize preset (ASan + UBSan), the clang preset, the two Linux ECU cross builds under
# qemu-user and the two bare-metal builds under qemu-system-arm. Exits non-zero on the first
# failure.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
if command -v clang-format >/dev/null 2>&1; then
  git ls-files '*.hpp' '*.cpp' | xargs clang-format --dry-run --Werror
  echo "format: clean"
fi
for preset in ${VSE_TEST_PRESETS:-release sanitize clang aarch64-linux-gnu arm-linux-gnueabihf cortex-m7 cortex-m4f}; do
  echo "=== preset $preset"
  cmake --workflow --preset "$preset"
done
