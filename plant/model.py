"""The Exudyn side of the plant: one rigid body, three loads, one persistent solver.

:class:`RigidBodyModel` owns an Exudyn ``SystemContainer`` with a single
``NodeRigidBodyRotVecLG`` node (``exu.NodeType.RotationRotationVector``), an
``ObjectRigidBody`` in zero gravity and three loads on a node marker:

* a body-fixed force (``LoadForceVector(bodyFixed=True)``), N, body frame;
* a body-fixed torque (``LoadTorqueVector(bodyFixed=True)``), N m, body frame;
* a world-fixed force (``LoadForceVector(bodyFixed=False)``), N, world frame.

The system is assembled once and integrated by ONE ``exu.MainSolverExplicit``
(RK44, fixed step, Lie-group integration of the rotation vector), initialized
once with ``InitializeSolver``.  A control step from ``t`` to ``t + dt`` is::

    solver.it.maxStepSize = dt / substeps       # only when dt changes
    solver.it.startTime = t                     # UpdateCurrentTime: t_k = startTime + k h
    solver.it.endTime = t + dt                  # SolveSteps loops until t_k >= endTime - 1e-10
    settings.timeIntegration.endTime = t + dt   # some Exudyn versions copy it into it.endTime
    solver.SolveSteps(mbs, settings)

``SolveSteps`` restarts its step counter, takes ``currentStepSize = maxStepSize``
and integrates from the *current* state (``systemData`` configuration
``Current``) -- the explicit solver keeps no other history, so writing the
current ODE2 coordinates and velocities (``SetODE2Coordinates`` /
``SetODE2Coordinates_t``) is a complete, exact state restore.

Coordinates: ``q = [x, y, z, nu_x, nu_y, nu_z]`` (world position in m, rotation
vector in rad; reference coordinates are zero), velocities
``v = [vx, vy, vz, wx, wy, wz]`` (world velocity in m/s, **body-frame** angular
velocity in rad/s, as the Lie-group node defines them).
"""

from __future__ import annotations

from collections.abc import Sequence

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    LoadForceVector,
    LoadTorqueVector,
    MarkerNodeRigid,
    NodeRigidBodyRotVecLG,
    ObjectRigidBody,
)

__all__ = ["RigidBodyModel", "solver_settings", "exudyn_inertia"]

_CURRENT = exu.ConfigurationType.Current


def exudyn_inertia(inertia: np.ndarray) -> list[float]:
    """Exudyn's six inertia components of a symmetric 3x3 tensor.

    Parameters
    ----------
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the centre of mass, body frame, kg m^2.

    Returns
    -------
    list of float
        ``[Jxx, Jyy, Jzz, Jyz, Jxz, Jxy]`` (the ``ObjectRigidBody.inertia`` order).
    """
    J = np.asarray(inertia, dtype=float)
    return [J[0, 0], J[1, 1], J[2, 2], J[1, 2], J[0, 2], J[0, 1]]


def solver_settings(substeps: int) -> exu.SimulationSettings:
    """Simulation settings for the persistent explicit solver.

    RK44 with a fixed step (no adaptive or automatic step size), Lie-group
    integration (required for rotation-vector nodes: without it the rotation
    vector is integrated as if its derivative were the angular velocity), no
    end-of-step acceleration evaluation (accelerations are not needed and it
    would double the right-hand-side evaluations), no files, no console output.

    Parameters
    ----------
    substeps : int
        Integration steps per control step (placeholder until the first step).
    """
    s = exu.SimulationSettings()
    ti = s.timeIntegration
    ti.solverType = exu.DynamicSolverType.RK44
    ti.explicit.useLieGroupIntegration = True
    ti.explicit.computeEndOfStepAccelerations = False
    ti.adaptiveStep = False
    ti.automaticStepSize = False
    ti.verboseMode = 0
    ti.verboseModeFile = 0
    ti.numberOfSteps = substeps
    s.solution.file.write = False
    s.solution.file.writeInitialValues = False
    s.solution.file.writeHeader = False
    s.solution.file.writeFooter = False
    s.solution.sensors.active = False
    s.solution.restart.write = False
    s.show.computationTime = False
    s.show.statistics = False
    s.show.globalTimers = False
    return s


class RigidBodyModel:
    """One free rigid body integrated by a persistent explicit Exudyn solver.

    Parameters
    ----------
    mass : float
        Mass, kg.
    inertia : ndarray, shape (3, 3)
        Inertia tensor about the centre of mass, body frame, kg m^2.
    substeps : int
        RK44 steps per control step.
    """

    def __init__(self, mass: float, inertia: np.ndarray, substeps: int):
        self.mass = float(mass)
        self.inertia = np.array(inertia, dtype=float)
        self.substeps = int(substeps)
        self._sc = None
        self.mbs = None
        self.solver = None

    # -- life cycle -----------------------------------------------------------------
    def build(self, start_time: float, q0: Sequence[float], v0: Sequence[float]) -> None:
        """Create, assemble and initialize the system and the solver (once).

        Parameters
        ----------
        start_time : float
            Initial time, s.
        q0, v0 : sequence of 6 float
            Initial coordinates and velocities (see the module docstring).
        """
        self._sc = exu.SystemContainer()
        mbs = self._sc.AddSystem()
        node = mbs.AddNode(
            NodeRigidBodyRotVecLG(
                referenceCoordinates=[0.0] * 6,
                initialCoordinates=[float(x) for x in q0],
                initialVelocities=[float(x) for x in v0],
            )
        )
        mbs.AddObject(ObjectRigidBody(mass=self.mass, inertia=exudyn_inertia(self.inertia), nodeNumber=node))
        marker = mbs.AddMarker(MarkerNodeRigid(nodeNumber=node))
        self.load_force = mbs.AddLoad(LoadForceVector(markerNumber=marker, loadVector=[0.0] * 3, bodyFixed=True))
        self.load_torque = mbs.AddLoad(LoadTorqueVector(markerNumber=marker, loadVector=[0.0] * 3, bodyFixed=True))
        self.load_world = mbs.AddLoad(LoadForceVector(markerNumber=marker, loadVector=[0.0] * 3, bodyFixed=False))
        mbs.Assemble()
        self.node = node
        self.mbs = mbs
        self.settings = solver_settings(self.substeps)
        ti = self.settings.timeIntegration
        ti.startTime = float(start_time)
        ti.endTime = float(start_time) + 1.0  # placeholder; every step moves it
        self.solver = exu.MainSolverExplicit()
        if not self.solver.InitializeSolver(mbs, self.settings):
            raise RuntimeError(f"Exudyn InitializeSolver failed: {self.solver.GetErrorString()}")
        self._it = self.solver.it  # a reference into the solver: writes persist
        self._ti = ti
        self._solve = self.solver.SolveSteps
        self._dt = None
        self._refresh_views()

    def close(self) -> None:
        """Finalize the solver and release the Exudyn system (idempotent)."""
        self.q = self.v = None
        self._solve = None
        if self.solver is not None and self.mbs is not None:
            self.solver.FinalizeSolver(self.mbs, self.settings)
        self.solver = None
        self.mbs = None
        if self._sc is not None:
            self._sc.Reset()
        self._sc = None

    def _refresh_views(self) -> None:
        """Views (no copy) of the current coordinates and velocities."""
        sd = self.mbs.systemData
        self.q = sd.GetODE2Coordinates(configuration=_CURRENT, copy=False)
        self.v = sd.GetODE2Coordinates_t(configuration=_CURRENT, copy=False)

    # -- stepping -------------------------------------------------------------------
    def advance(self, t: float, dt: float) -> bool:
        """Integrate from ``t`` to ``t + dt`` (s) with the loads last set.

        Sets ``it.startTime = t`` (the solver's step times are
        ``startTime + k h``, no running sum), ``it.endTime`` (the loop's end
        test) and the settings' ``endTime`` (Exudyn sources whose
        ``InitializeStep`` copy it into ``it.endTime`` would otherwise undo the
        previous assignment; exudyn 1.13.6 does not), then calls ``SolveSteps``.

        Returns
        -------
        bool
            The success flag of ``SolveSteps``.
        """
        if dt != self._dt:
            self._it.maxStepSize = dt / self.substeps
            self._dt = dt
        it = self._it
        it.startTime = t
        it.endTime = self._ti.endTime = t + dt
        return self._solve(self.mbs, self.settings)

    # -- state ----------------------------------------------------------------------
    def rotation_matrix(self) -> np.ndarray:
        """Rotation matrix body -> world of the current configuration, shape (3, 3)."""
        return self.mbs.GetNodeOutput(self.node, exu.OutputVariableType.RotationMatrix).reshape(3, 3)

    def get_coordinates(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
        """Copies of ``(q, v, a, time)`` of the current configuration."""
        sd = self.mbs.systemData
        return (
            np.array(self.q),
            np.array(self.v),
            np.array(sd.GetODE2Coordinates_tt(configuration=_CURRENT)),
            sd.GetTime(_CURRENT),
        )

    def set_coordinates(self, q, v, a=None, time: float | None = None) -> None:
        """Write the current configuration (the state the next step starts from)."""
        sd = self.mbs.systemData
        sd.SetODE2Coordinates(np.asarray(q, dtype=float), configuration=_CURRENT)
        sd.SetODE2Coordinates_t(np.asarray(v, dtype=float), configuration=_CURRENT)
        sd.SetODE2Coordinates_tt(np.zeros(6) if a is None else np.asarray(a, dtype=float), configuration=_CURRENT)
        if time is not None:
            sd.SetTime(float(time), _CURRENT)
            self._it.currentTime = float(time)
        self._refresh_views()
