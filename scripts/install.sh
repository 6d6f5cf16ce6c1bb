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
installed=""
if [ -n "$uv" ]; then
    echo "install (uv): $*"
    if "$uv" pip install -q --python "$py" "$@"; then
        installed=1
    else
        echo "install: uv failed (above); installing with pip instead" >&2
    fi
fi
if [ -z "$installed" ]; then
    echo "install (pip): $*"
    "$py" -m pip install -q --disable-pip-version-check "$@"
fi

# Bytecode for everything installed, and for the editable source tree (src/, when there is one): uv writes none,
# and where PYTHONDONTWRITEBYTECODE is set (as on our CI machines) no import writes any either, so every process
# would compile numpy, scipy, pandas and rotortrim from source again: measured on the 2-core machine, `import
# numpy` 0.43 s -> 0.14 s, `import xarray, pandas` 4.7 s -> 1.5 s of CPU, `rotortrim trim --speed 30` as a process
# 0.51 s -> 0.30 s (docs/performance.md). A stale .pyc is never used (its source's time stamp is checked).
# About 20 s on 2 cores; a file that does not compile is left to its import (compileall names it).
site=$("$py" -c "import sysconfig; print(sysconfig.get_path('purelib')); print(sysconfig.get_path('platlib'))" \
       | sort -u)
src=""
if [ -d src ]; then
    src=src
fi
# shellcheck disable=SC2086  # the site directories are one per line, without spaces
"$py" -m compileall -q -j 0 $site $src || \
    echo "install: some files were not compiled to bytecode (above); their imports compile them" >&2
