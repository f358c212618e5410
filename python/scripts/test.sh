#!/usr/bin/env bash
# The Python side's tests: builds the bevy_hydro wheel from the repository into a virtual
# environment (.venv-python, ignored by git) with the test extras and Ray, and runs pytest
# (the environments, gymnasium's env checker, the vector environment, a numpy-only learning
# smoke test and a sweep on a local Ray instance). Called by .ci/run; `cargo test` stays free
# of Python.
set -euo pipefail
cd "$(dirname "$0")/../.."

venv=.venv-python
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
# the dev profile, which shares the build of `cargo test` (a user's `pip install ./python` builds
# the release profile, pyproject.toml's)
MATURIN_PEP517_ARGS="${MATURIN_PEP517_ARGS:---profile dev}" "$venv/bin/pip" install --quiet "./python[test,ray]"
"$venv/bin/python" -m pytest -q python/tests "$@"
