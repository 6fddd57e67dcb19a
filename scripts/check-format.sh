#!/usr/bin/env bash
# Report where the C++ sources differ from .clang-format (Google-based, 120 columns):
# clang-format --dry-run on every tracked .cpp/.hpp/.h/.inc outside third_party/.
# Informational by default (exit 0); SNNCTRL_STRICT_FORMAT=1 makes any difference fail.
# clang-format (16 or newer) is $CLANG_FORMAT, else the one on PATH (pip install clang-format).
#   bash scripts/check-format.sh            summary: files that would change
#   bash scripts/check-format.sh -v         and clang-format's messages
#   bash scripts/check-format.sh FILE...    only these files
set -euo pipefail
cd "$(dirname "$0")/.."
verbose=0
if [ "${1:-}" = -v ]; then verbose=1; shift; fi
CF=${CLANG_FORMAT:-clang-format}
if ! command -v "$CF" >/dev/null 2>&1; then
  echo "check-format: clang-format not found (apt-get install clang-format, or pip install clang-format)" >&2
  [ "${SNNCTRL_STRICT_FORMAT:-0}" = 1 ] && exit 1
  exit 0
fi
major=$("$CF" --version | grep -o 'version [0-9]*' | grep -o '[0-9]*$')
if [ "${major:-0}" -lt 16 ]; then  # AlignTrailingComments: {Kind: Leave} needs 16
  echo "check-format: $CF is version $major; .clang-format needs 16 or newer (pip install clang-format)" >&2
  [ "${SNNCTRL_STRICT_FORMAT:-0}" = 1 ] && exit 1
  exit 0
fi
if [ "$#" -gt 0 ]; then files=("$@"); else
  mapfile -t files < <(git ls-files '*.cpp' '*.hpp' '*.h' '*.inc' | grep -v '/third_party/')
fi
changed=0 warnings=0
for f in "${files[@]}"; do
  out=$("$CF" --dry-run "$f" 2>&1 || true)
  n=$(grep -c "warning:" <<<"$out" || true)
  if [ "$n" -gt 0 ]; then
    changed=$((changed + 1)); warnings=$((warnings + n))
    echo "  $f: $n place(s)"
    [ "$verbose" = 1 ] && echo "$out"
  fi
done
echo "== check-format ($("$CF" --version | grep -o 'version [0-9.]*')): $changed of ${#files[@]} files would change ($warnings places); clang-format -i FILE formats one"
if [ "$changed" -gt 0 ] && [ "${SNNCTRL_STRICT_FORMAT:-0}" = 1 ]; then exit 1; fi
exit 0
