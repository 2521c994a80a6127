"""Reads snapshot N of a run with h5py and meshio and checks every dataset
against the run's CSV snapshot of the same step (written with round-trip
precision, so the values must agree exactly).

Usage: check_snapshot.py RUN_DIR N TIME DIMENSION
Prints one line per check; exits 1 on the first mismatch.
"""
import csv
import sys

import h5py
import meshio
import numpy as np

run, index, time, dim = sys.argv[1], int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
stem = f"{run}/snapshot_{index:04d}"


def fail(message):
    print(f"MISMATCH: {message}")
    sys.exit(1)


def same(name, got, expected):
    got, expected = np.asarray(got), np.asarray(expected)
    if got.shape != expected.shape:
        fail(f"{name}: shape {got.shape} != {expected.shape}")
    if not np.array_equal(got, expected):
        worst = np.max(np.abs(got.astype(float) - expected.astype(float)))
        fail(f"{name}: differs by up to {worst:e}")
    print(f"ok {name} {got.shape}")


with open(f"{stem}.csv") as f:
    rows = list(csv.DictReader(f))
n = len(rows)
axes = "xyz"[:dim]
col = lambda name: np.array([float(r[name]) for r in rows])
pad = lambda names: np.column_stack([col(a) for a in names] + [np.zeros(n)] * (3 - dim))
expected = {
    "Coordinates": pad(axes),
    "Velocities": pad(["v" + a for a in axes]),
    "Masses": col("mass"),
    "Density": col("rho"),
    "InternalEnergy": col("u"),
    "Pressure": col("p"),
    "SmoothingLength": col("h"),
    "ParticleIDs": np.array([int(r["id"]) for r in rows], dtype=np.uint64),
}

with h5py.File(f"{stem}.h5", "r") as f:
    header = f["Header"].attrs
    same("Header/Time", header["Time"], time)
    same("Header/Dimension", header["Dimension"], dim)
    same("Header/NumPart_ThisFile", header["NumPart_ThisFile"], [n, 0, 0, 0, 0, 0])
    same("Header/NumPart_Total", header["NumPart_Total"], [n, 0, 0, 0, 0, 0])
    if len(header["BoxSize"]) != 3 or not np.all(header["BoxSize"][:dim] > 0):
        fail(f"Header/BoxSize {header['BoxSize']}")
    print("ok Header/BoxSize", header["BoxSize"])
    units = f["Units"].attrs
    same("Units/U_L", units["Unit length in cgs (U_L)"], 1.0)
    parameters = f["Parameters"].attrs
    for key in ["scheme.kind", "scheme.kernel", "time.t_end", "problem.dimension"]:
        if key not in parameters:
            fail(f"Parameters/{key} missing")
    same("Parameters/problem.dimension", int(parameters["problem.dimension"]), dim)
    gas = f["PartType0"]
    if sorted(gas.keys()) != sorted(expected.keys()):
        fail(f"PartType0 datasets {sorted(gas.keys())}")
    for name, values in expected.items():
        same(f"PartType0/{name}", gas[name][...], values)

mesh = meshio.read(f"{stem}.vtu")
same("vtu/points", mesh.points, expected["Coordinates"])
same("vtu/Velocity", mesh.point_data["Velocity"], expected["Velocities"])
for vtu, h5 in [("Mass", "Masses"), ("Density", "Density"), ("InternalEnergy", "InternalEnergy"),
                ("Pressure", "Pressure"), ("SmoothingLength", "SmoothingLength")]:
    same(f"vtu/{vtu}", mesh.point_data[vtu], expected[h5])
same("vtu/ParticleID", mesh.point_data["ParticleID"], expected["ParticleIDs"].astype(np.int64))
if mesh.cells[0].type != "vertex" or len(mesh.cells[0].data) != n:
    fail(f"vtu cells {mesh.cells[0].type} x {len(mesh.cells[0].data)}")
print("ok vtu/cells vertex", n)
print("all checks passed")
