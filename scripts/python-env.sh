#!/usr/bin/env bash
# Creates (once) the Python virtual environment the interoperability tests
# read snapshots with: h5py for the HDF5 snapshots, meshio for the VTU ones,
# and the readers written for SWIFT's snapshots: swiftsimio, yt, pynbody.
# numpy stays below 2.4: yt 4.4.3 converts SWIFT's length-1 header arrays
# with int() and float(), which numpy 2.4 refuses.
# Usage: scripts/python-env.sh DIR   (prints DIR/bin/python when ready)
set -euo pipefail
venv="${1:?usage: python-env.sh DIR}"
packages=("h5py==3.16.0" "meshio==5.3.5" "numpy>=2.3,<2.4" "swiftsimio==12.4.0" "yt==4.4.3"
    "pynbody==2.8.0")
if [ ! -x "$venv/bin/python" ] ||
    ! "$venv/bin/python" -c "import h5py, meshio, numpy, swiftsimio, yt, pynbody" 2>/dev/null ||
    ! "$venv/bin/python" -c "import numpy, sys; sys.exit(tuple(map(int, numpy.__version__.split('.')[:2])) >= (2, 4))" 2>/dev/null; then
    python3 -m venv "$venv" >&2
    "$venv/bin/pip" install --quiet --disable-pip-version-check "${packages[@]}" >&2
fi
echo "$venv/bin/python"
