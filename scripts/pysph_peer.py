"""The performance peer of `cargo xtask bench --peer pysph`: PySPH advancing
the same particles as this code's `uniform` benchmark case.

It reads the initial state that `sph-run run uniform` wrote (a CSV snapshot:
positions, velocities, masses, internal energies and smoothing lengths of
the jittered lattice in the periodic box [-0.5, 0.5]^3), advances it by a
fixed number of steps with one of PySPH's gas-dynamics schemes and the cubic
spline at the same `h / (m/rho)^(1/3)` (1.2: 58 neighbours), and prints one
line, `RATE <particle-updates per second> <particles> <steps timed>`.

The rate is timed as this code's is: from the end of the first step to the
end of the last (the set-up, PySPH's compilation of the equations and the
first step are left out), particles times steps over that time.

Schemes (`--scheme`):
- `mpm`: `GasDScheme` with the grad-h density iteration (Price 2012), the
  counterpart of `sph` and `gradh-sph`; alpha 1, beta 2, conduction 0.1 as
  PySPH's defaults.
- `gsph`: `GSPHScheme` (Inutsuka 2002) with the exact Riemann solver and
  Inutsuka's MUSCL interpolation, the counterpart of `gsph`.

Threads: PySPH's OpenMP build with `--openmp` where `--threads` > 1, the
serial build otherwise (OMP_NUM_THREADS is set to the same count).
"""

import argparse
import os
import sys
import time

import numpy as np


def read_snapshot(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    need = ["x", "y", "z", "vx", "vy", "vz", "mass", "rho", "u", "h"]
    missing = [n for n in need if n not in data.dtype.names]
    if missing:
        sys.exit(f"pysph_peer: {path} has no column {missing[0]} (a 3D CSV snapshot is needed)")
    return data


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--snapshot", required=True, help="sph-run's initial CSV snapshot")
    parser.add_argument("--scheme", choices=["mpm", "gsph"], required=True)
    parser.add_argument("--steps", type=int, default=10, help="steps to time (one more is run)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument(
        "--dt", type=float, default=None,
        help="the fixed time step (default: 0.3 min(h) / max(c + |v|), this code's CFL step)",
    )
    parser.add_argument("--gamma", type=float, default=5.0 / 3.0)
    parser.add_argument("--kernel-factor", type=float, default=1.2)
    parser.add_argument("--out", required=True, help="PySPH's output directory")
    args = parser.parse_args()
    if args.steps < 1 or args.threads < 1 or (args.dt is not None and not args.dt > 0.0):
        sys.exit("pysph_peer: --steps and --threads must be at least 1 and --dt positive")
    os.environ["OMP_NUM_THREADS"] = str(args.threads)

    # Imported after OMP_NUM_THREADS is set.
    from pysph.base.kernels import CubicSpline
    from pysph.base.nnps import DomainManager
    from pysph.base.utils import get_particle_array
    from pysph.solver.application import Application
    from pysph.sph.scheme import GasDScheme, GSPHScheme

    state = read_snapshot(args.snapshot)
    n = len(state)
    gamma = args.gamma
    c = np.sqrt(gamma * (gamma - 1.0) * state["u"])
    speed = np.sqrt(state["vx"] ** 2 + state["vy"] ** 2 + state["vz"] ** 2)
    dt = args.dt if args.dt is not None else 0.3 * state["h"].min() / (c + speed).max()

    class Uniform(Application):
        def initialize(self):
            self.stamps = []

        def create_domain(self):
            return DomainManager(
                xmin=-0.5, xmax=0.5, ymin=-0.5, ymax=0.5, zmin=-0.5, zmax=0.5,
                periodic_in_x=True, periodic_in_y=True, periodic_in_z=True,
            )

        def create_particles(self):
            rho = state["rho"]
            e = state["u"]
            p = (gamma - 1.0) * rho * e
            fluid = get_particle_array(
                name="fluid",
                x=state["x"], y=state["y"], z=state["z"],
                u=state["vx"], v=state["vy"], w=state["vz"],
                m=state["mass"], rho=rho, e=e, p=p, h=state["h"], h0=state["h"].copy(),
                cs=np.sqrt(gamma * p / rho),
            )
            self.scheme.setup_properties([fluid])
            return [fluid]

        def create_scheme(self):
            if args.scheme == "mpm":
                return GasDScheme(
                    fluids=["fluid"], solids=[], dim=3, gamma=gamma,
                    kernel_factor=args.kernel_factor, alpha1=1.0, alpha2=0.1, beta=2.0,
                    has_ghosts=True,
                )
            return GSPHScheme(
                fluids=["fluid"], solids=[], dim=3, gamma=gamma,
                kernel_factor=args.kernel_factor, g1=0.0, g2=0.0, rsolver=2,
                interpolation=1, monotonicity=1, interface_zero=True, hybrid=False,
                niter=20, tol=1e-6, has_ghosts=True,
            )

        def configure_scheme(self):
            steps = args.steps + 1
            self.scheme.configure_solver(
                kernel=CubicSpline(dim=3), dt=dt, tf=dt * (steps + 0.5),
                adaptive_timestep=False, pfreq=10**9,
            )

        def post_step(self, solver):
            self.stamps.append(time.perf_counter())

    app = Uniform(output_dir=args.out)
    argv = ["--disable-output", "-q", "--max-steps", str(args.steps + 1)]
    if args.threads > 1:
        argv.append("--openmp")
    app.run(argv)
    stamps = app.stamps
    if len(stamps) < 2:
        sys.exit(f"pysph_peer: only {len(stamps)} steps ran")
    timed = len(stamps) - 1
    rate = n * timed / (stamps[-1] - stamps[0])
    print(f"RATE {rate:.6g} {n} {timed}")


if __name__ == "__main__":
    main()
