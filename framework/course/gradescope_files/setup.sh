#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder's image (Ubuntu 22.04), in
# /autograder/source, where the autograder archive was unpacked: the system packages that EGL
# and Mesa need (headless OpenGL on the CPU, llvmpipe), Python >= 3.11, the project in a virtual
# environment, and a self-check that renders the solution's images of the scene tests' views
# (drawn from the presets by the archive's own seed) once, into the cache every run reads, and
# fails the build unless the solutions score full marks and the stubs nothing on this image.
set -euo pipefail
ROOT="${AUTOGRADER_ROOT:-/autograder}"
SOURCE="$ROOT/source"

if [ -z "${ATMOS_SKIP_SYSTEM_PACKAGES:-}" ]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update
    apt-get install -y --no-install-recommends \
        libegl1 libegl-mesa0 libgl1-mesa-dri python3-venv python3-pip
fi

# Ubuntu 22.04's python3 is 3.10; the project needs 3.11 (tomllib), packaged there as python3.11.
PYTHON=""
for candidate in python3.13 python3.12 python3.11 python3; do
    if command -v "$candidate" >/dev/null 2>&1 &&
        "$candidate" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
        PYTHON="$candidate"
        break
    fi
done
if [ -z "$PYTHON" ]; then
    apt-get install -y --no-install-recommends python3.11 python3.11-venv
    PYTHON=python3.11
fi

"$PYTHON" -m venv "$SOURCE/.venv"
"$SOURCE/.venv/bin/python" -m pip install --quiet --upgrade pip
"$SOURCE/.venv/bin/python" -m pip install --quiet -e "$SOURCE"

export ATMOS_CACHE="$SOURCE/.cache/atmos"
cd "$SOURCE"
"$SOURCE/.venv/bin/python" -m framework.course.gradescope selfcheck
