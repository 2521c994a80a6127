#!/usr/bin/env bash
# Creates (once) the Python virtual environment of the performance peer,
# PySPH 1.0b2 from the package registry (built from its source with the
# machine's C compiler; PySPH compiles each problem's equations with
# Cython at its first run and caches them in ~/.pysph).
# Usage: scripts/pysph-env.sh DIR   (prints DIR/bin/python when ready)
set -euo pipefail
venv="${1:?usage: pysph-env.sh DIR}"
packages=("pysph==1.0b2" "numpy>=2.3,<2.4" "cython>=3,<3.4" "mako" "compyle==0.9.1"
    "cyarray==1.2" "pytools" "setuptools")
if [ ! -x "$venv/bin/python" ] ||
    ! "$venv/bin/python" -c "import pysph, pysph.solver.application, compyle" 2>/dev/null; then
    python3 -m venv "$venv" >&2
    # PySPH's build imports numpy, Cython and its own array types.
    "$venv/bin/pip" install --quiet --disable-pip-version-check "numpy>=2.3,<2.4" \
        "cython>=3,<3.4" "cyarray==1.2" "compyle==0.9.1" "mako" "setuptools" "wheel" >&2
    "$venv/bin/pip" install --quiet --disable-pip-version-check --no-build-isolation \
        "${packages[@]}" >&2
fi
echo "$venv/bin/python"
