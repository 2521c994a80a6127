#!/usr/bin/env bash
# Creates (once) the Python virtual environment the interoperability tests
# read snapshots with: h5py for the HDF5 snapshots, meshio for the VTU ones.
# Usage: scripts/python-env.sh DIR   (prints DIR/bin/python when ready)
set -euo pipefail
venv="${1:?usage: python-env.sh DIR}"
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import h5py, meshio, numpy" 2>/dev/null; then
    python3 -m venv "$venv" >&2
    "$venv/bin/pip" install --quiet --disable-pip-version-check \
        "h5py==3.16.0" "meshio==5.3.5" "numpy>=2,<3" >&2
fi
echo "$venv/bin/python"
