#!/usr/bin/env bash
# Build the documentation site: installs the `docs` extra's tools (sphinx, numpydoc,
# myst-parser, furo; not the package, which must be importable already), then
#   sphinx-build -W --keep-going -b html docs build/docs
# (every warning an error). The methods page comes from the core's registry at build time;
# docs/scenarios.md must be what scripts/gen_scenarios.py writes (checked by the build).
# SNNCTRL_DOCS_SKIP_INSTALL=1 skips the install; extra arguments go to sphinx-build.
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
PY=${PYTHON:-python3}
OUT=${SNNCTRL_DOCS_OUT:-build/docs}
if [ "${SNNCTRL_DOCS_SKIP_INSTALL:-0}" != 1 ]; then
  mapfile -t reqs < <("$PY" scripts/extra_requirements.py docs)
  "$PY" -m pip install -q --disable-pip-version-check "${reqs[@]}" 2>&1 | grep -v "^WARNING: Location" || true
fi
"$PY" -c "import snnctrl" || { echo "build-docs: snnctrl is not importable; install the package first" >&2; exit 1; }
echo "== docs: sphinx-build -W --keep-going -b html docs $OUT"
rm -rf "$OUT" build/docs-doctrees
"$PY" -m sphinx -W --keep-going -q -b html -d build/docs-doctrees docs "$OUT" "$@"
echo "== docs built in $(( $(date +%s) - start )) s: $OUT/index.html"
