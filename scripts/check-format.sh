#!/usr/bin/env bash
# Fails, naming each file and line, when a C++ file of the tree is not as the
# repository's .clang-format (Google-based, 120 columns) writes it. The test
# command runs it (ctest: Format.TreeIsClangFormatted); to fix the tree:
#   scripts/check-format.sh --fix
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(find src pipeline tests bench fuzz \( -name '*.cc' -o -name '*.h' \) -not -path 'tests/data/*' | sort)
if [ "${1:-}" = --fix ]; then
  clang-format -i "${files[@]}"
else
  clang-format --dry-run -Werror "${files[@]}"
fi
