#!/usr/bin/env bash
# Smoke test of the package as a user installs it: build the wheel, install it (not editable) into a
# fresh virtual environment, and run it from a directory outside the repository, so that nothing can
# come from the checkout. Fails if the wheel lacks a file the package reads (the model, scenarios).
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# Build from a copy of the files git knows (tracked, or new and not ignored): a wheel built in the
# checkout would reuse stale build/ and *.egg-info/ folders, which can put back a file the package
# data leaves out.
mkdir "$work/src"
git -C "$repo" ls-files -z --cached --others --exclude-standard \
    | tar -C "$repo" --null --files-from=- --ignore-failed-read -cf - | tar -C "$work/src" -xf -
python3 -m pip wheel --quiet --no-deps "$work/src" --wheel-dir "$work/dist"
python3 -m venv "$work/venv"
"$work/venv/bin/python" -m pip install --quiet --upgrade pip
"$work/venv/bin/python" -m pip install --quiet "$work"/dist/dcm_drake-*.whl

mkdir "$work/run" && cd "$work/run"
export PATH="$work/venv/bin:$PATH"
python -c "import dcm_drake, sys; assert '/site-packages/' in dcm_drake.__file__, dcm_drake.__file__"
python -m dcm_drake --version
python -m dcm_drake list
python -m dcm_drake run stand --duration 0.5
python -c "import dcm_drake; print(dcm_drake.plan_walk(4).footsteps[-1])"
# Nothing written to the current directory.
test -z "$(ls -A)" || { echo "smoke test wrote into the current directory: $(ls -A)" >&2; exit 1; }
echo "wheel smoke test passed"
