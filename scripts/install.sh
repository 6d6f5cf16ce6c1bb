#!/bin/sh
# Install requirements into a virtual environment, with the tested versions.
#
#     scripts/install.sh VENV REQUIREMENT...      e.g. scripts/install.sh .venv -e '.[dev]'
#
# Versions: constraints.txt (the exact set the suite passed with; see the Makefile's `constraints`), or
# ROTORTRIM_CONSTRAINTS=FILE; ROTORTRIM_CONSTRAINTS= (empty) installs the newest releases.
# Installer: uv when it can be had (on PATH, or installed into VENV from the package registry), because it
# installs several times faster than pip; pip when it cannot (or ROTORTRIM_NO_UV=1), and when uv fails.
set -eu
venv=$1
shift
py="$venv/bin/python"
constraints=${ROTORTRIM_CONSTRAINTS-constraints.txt}
set -- ${constraints:+-c "$constraints"} "$@"

uv=""
if [ -z "${ROTORTRIM_NO_UV:-}" ]; then
    uv=$(command -v uv || true)
    if [ -z "$uv" ] && "$py" -m pip install -q --disable-pip-version-check uv >/dev/null 2>&1; then
        uv="$venv/bin/uv"
    fi
fi
if [ -n "$uv" ]; then
    echo "install (uv): $*"
    if "$uv" pip install -q --python "$py" "$@"; then
        exit 0
    fi
    echo "install: uv failed (above); installing with pip instead" >&2
fi
echo "install (pip): $*"
exec "$py" -m pip install -q --disable-pip-version-check "$@"
