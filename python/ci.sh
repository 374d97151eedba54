#!/usr/bin/env bash
# The Python package's CI: a fresh venv in a temporary folder, maturin + pytest + numpy from PyPI, the
# wheel built and installed, the pytest suite run (with the CLI binary for the CLI-equality tests).
# Exits non-zero on any failure. Run from anywhere: bash python/ci.sh
#
# Build speed on a 2-core machine: the wheel is built with the dev profile (python/Cargo.toml repeats
# the main workspace's exactly) into the main target folder, so that what `cargo test --workspace`
# compiled there is reused where the features agree. They do not above num-traits (numpy turns on its
# i128 feature): meshopt, image, naga, wgpu and the stage crates are compiled once more, ~15 min the
# first time on 2 cores, then kept in the target folder (seconds for a change to python/src).
# Run it after the main tests.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(dirname "$here")"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$repo/target}"
start=$SECONDS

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
