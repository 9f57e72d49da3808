#!/usr/bin/env bash
# style.clang_format: every C++ file of the repository is as the root .clang-format writes it
# (ARCHITECTURE.md, STYLE). Lists the files that are not, with the command that fixes them.
#   check_format.sh SOURCE_DIR
set -euo pipefail
src=$1
format=$(command -v clang-format-14 || command -v clang-format || true)
if [ -z "$format" ]; then
  echo "SKIPPED: clang-format-14 not installed: make test-deps installs it"
  exit 77
fi
cd "$src"
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
else
  mapfile -t files < <(find app analysis bench export h5 sim tests -name '*.cpp' -o -name '*.hpp' | sort)
fi
[ ${#files[@]} -gt 0 ] || { echo "FAILED: no C++ files found under $src"; exit 1; }
bad=()
for f in "${files[@]}"; do
  "$format" --dry-run -Werror "$f" >/dev/null 2>&1 || bad+=("$f")
done
if [ ${#bad[@]} -gt 0 ]; then
  echo "FAILED: ${#bad[@]} of ${#files[@]} C++ files differ from $format's output:"
  printf '  %s\n' "${bad[@]}"
  echo "fix: $format -i ${bad[*]}"
  exit 1
fi
echo "${#files[@]} C++ files formatted ($format)"
