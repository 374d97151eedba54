#!/usr/bin/env bash
# The Python package's CI: a fresh venv in a temporary folder, maturin + pytest + numpy from PyPI, the
# wheel built and installed, the pytest suite run (with the CLI binary for the CLI-equality tests).
# Exits non-zero on any failure. Run from anywhere: bash python/ci.sh
#
# Build speed on a 2-core machine: the wheel is built with the dev profile (python/Cargo.toml repeats
# the main workspace's exactly) into the main target folder, so that what `cargo test --workspace`
# compiled there is reused: only pyo3, numpy, their dependencies and the bindings are compiled (about
# two minutes). That needs every crate both builds share to have the same features in both, which
# crates/workspace-hack arranges; the first step below fails, naming the crates, when a dependency
# change breaks it (the wheel would then recompile wgpu and everything above it: ~15 minutes).
# Run it after the main tests. `bash python/ci.sh --check-features` runs the first step only.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(dirname "$here")"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$repo/target}"
start=$SECONDS

# Every crate's features as `cargo test --workspace` resolves them there, and as maturin resolves them here.
features() {
  cargo tree --locked "$@" -e normal,build,dev --prefix none -f '{p}|{f}' \
    | sed -e 's/ (\*)$//' -e 's/ (proc-macro)$//' -e 's/ ([^)]*)|/|/' | sort -u
}
main_features="$(cd "$repo" && features --workspace)"
python_features="$(cd "$here" && features)"
differing="$(join -t '|' <(echo "$main_features") <(echo "$python_features") | awk -F'|' '$2 != $3')"
if [ -n "$differing" ]; then
  echo "python/ci.sh: these crates have other features in python/ than in the main workspace" >&2
  echo "(name|main's|python's); add the missing ones to crates/workspace-hack/Cargo.toml:" >&2
  echo "$differing" >&2
  exit 1
fi
echo "python/ci.sh: features agree with the main workspace's"
if [ "${1:-}" = "--check-features" ]; then
  exit 0
fi

scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
python3 -m venv "$scratch/venv"
# shellcheck disable=SC1091
. "$scratch/venv/bin/activate"
python -m pip install --quiet --disable-pip-version-check maturin pytest numpy
echo "python/ci.sh: venv ready ($((SECONDS - start)) s)"

# --strip: the dev profile's debug info would make a wheel of hundreds of MB.
maturin build --quiet --profile dev --strip -m "$here/Cargo.toml" -o "$scratch/wheels"
python -m pip install --quiet --disable-pip-version-check --no-index --find-links "$scratch/wheels" lodbake
echo "python/ci.sh: wheel built and installed ($((SECONDS - start)) s)"

# The CLI the equality tests compare with (already built by the main tests' `cargo test`).
(cd "$repo" && cargo build --quiet -p lodbake)
export LODBAKE_BIN="$CARGO_TARGET_DIR/debug/lodbake"

# From the scratch folder, so that `import lodbake` is the installed wheel, not python/python/lodbake.
cd "$scratch"
python -m pytest -q -p no:cacheprovider "$here/tests"
echo "python/ci.sh: done in $((SECONDS - start)) s"
