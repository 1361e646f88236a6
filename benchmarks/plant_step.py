"""Cost of one control step of the plant slave vs a bare Exudyn loop.

Both sides integrate the same rigid body (``NodeRigidBodyRotVecLG``, zero
gravity, the default robot's mass and inertia, the same three loads) with the
same persistent ``MainSolverExplicit`` (RK44, Lie group, ``substeps`` steps per
control step).  Per control step:

* plant: ``set({"thrust": u})``, ``step(t, dt)``, ``get(["sensors"])``;
* bare:  two ``SetLoadParameter`` (body force, body torque), move the solver's
  start and end time (``it.startTime``, ``it.endTime``, ``timeIntegration.endTime``), ``SolveSteps``, read the ODE2 coordinates and velocities.

Run as ``python benchmarks/plant_step.py [--steps N] [--substeps K] [--repeat R]``;
prints microseconds per control step of each side and their ratio (best of
``repeat`` runs, the two sides interleaved so that machine noise hits both).
"""

from __future__ import annotations

import argparse
import time

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    LoadForceVector,
    LoadTorqueVector,
    MarkerNodeRigid,
    NodeRigidBodyRotVecLG,
    ObjectRigidBody,
)

from astrobaby.plant.robot import exudyn_robot

DT = 0.01


class BareLoop:
    """The same body and solver, driven directly through Exudyn's Python interface."""

    def __init__(self, substeps: int, mass: float = 10.0, inertia=(1.0, 2.0, 2.5)):
        self.sc = exu.SystemContainer()
        mbs = self.mbs = self.sc.AddSystem()
        node = mbs.AddNode(NodeRigidBodyRotVecLG(referenceCoordinates=[0.0] * 6))
        mbs.AddObject(ObjectRigidBody(mass=mass, inertia=list(inertia) + [0.0] * 3, nodeNumber=node))
        marker = mbs.AddMarker(MarkerNodeRigid(nodeNumber=node))
        self.lf = mbs.AddLoad(LoadForceVector(markerNumber=marker, loadVector=[0.0] * 3, bodyFixed=True))
        self.lt = mbs.AddLoad(LoadTorqueVector(markerNumber=marker, loadVector=[0.0] * 3, bodyFixed=True))
        mbs.AddLoad(LoadForceVector(markerNumber=marker, loadVector=[0.0] * 3, bodyFixed=False))
        mbs.Assemble()
        s = self.settings = exu.SimulationSettings()
        ti = s.timeIntegration
        ti.solverType = exu.DynamicSolverType.RK44
        ti.explicit.useLieGroupIntegration = True
        ti.explicit.computeEndOfStepAccelerations = False
        ti.adaptiveStep = False
        ti.automaticStepSize = False
        ti.verboseMode = 0
        ti.startTime, ti.endTime, ti.numberOfSteps = 0.0, DT, substeps
        s.solution.file.write = False
        s.solution.file.writeInitialValues = False
        s.solution.sensors.active = False
        self.solver = exu.MainSolverExplicit()
        self.solver.InitializeSolver(mbs, s)

    def run(self, u_force, u_torque, k0: int, n: int) -> float:
        mbs, solver, s, sd = self.mbs, self.solver, self.settings, self.mbs.systemData
        it, ti = solver.it, s.timeIntegration
        t0 = time.perf_counter()
        for k in range(k0, k0 + n):
            mbs.SetLoadParameter(self.lf, "loadVector", u_force[k % len(u_force)])
            mbs.SetLoadParameter(self.lt, "loadVector", u_torque[k % len(u_torque)])
            it.startTime = k * DT
            it.endTime = ti.endTime = (k + 1) * DT
            solver.SolveSteps(mbs, s)
            sd.GetODE2Coordinates()
            sd.GetODE2Coordinates_t()
        return (time.perf_counter() - t0) / n * 1e6


def run_plant(robot, commands, k0: int, n: int) -> float:
    names = ["sensors"]
    set_, step, get = robot.set, robot.step, robot.get
    t0 = time.perf_counter()
    for k in range(k0, k0 + n):
        set_({"thrust": commands[k % len(commands)]})
        step(k * DT, DT)
        get(names)
    return (time.perf_counter() - t0) / n * 1e6


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--substeps", type=int, default=10)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--noise", action="store_true", help="plant with sensor noise and dropout")
    args = ap.parse_args()

    params = {"substeps": args.substeps}
    if args.noise:
        g = {"noise": 0.01, "dropout": 0.1}
        params["sensors"] = {"distance": g, "angles": g}
    robot = exudyn_robot("robot", params)
    robot.setup(0.0)
    bare = BareLoop(args.substeps)
    rng = np.random.default_rng(1)
    commands = [rng.uniform(robot.layout.lo, robot.layout.hi) for _ in range(64)]
    forces = [robot.layout.B_F @ u for u in commands]
    torques = [robot.layout.B_T @ u for u in commands]

    run_plant(robot, commands, 0, 200)  # warm up
    bare.run(forces, torques, 0, 200)
    plant_us, bare_us = [], []
    k = 200
    for _ in range(args.repeat):
        plant_us.append(run_plant(robot, commands, k, args.steps))
        bare_us.append(bare.run(forces, torques, k, args.steps))
        k += args.steps
    robot.terminate()
    p, b = min(plant_us), min(bare_us)
    print(f"substeps={args.substeps}  steps={args.steps}  repeat={args.repeat}  noise={args.noise}")
    print(f"plant slave : {p:8.1f} us/step  (set thrust, step, get sensors)")
    print(f"bare exudyn : {b:8.1f} us/step  (SetLoadParameter x2, SolveSteps, read coordinates)")
    print(f"ratio       : {p / b:8.3f}")


if __name__ == "__main__":
    main()
