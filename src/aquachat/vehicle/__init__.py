"""aquachat.vehicle: BlueROV2 6-DOF dynamics, thrusters, cascaded PID and the simulation loop.

Layers (like dm_control): :class:`Physics` (state, the one dynamics function, RK4, divergence
check) -> :class:`TrackingTask` (trajectory reference, PID, allocation) -> :func:`simulate`
(steps all vehicles, returns :class:`SimResult` objects). Users see the scenario frame
(x east, y north, z up); NED/body are internal (:mod:`aquachat.vehicle.frames`).
"""

from aquachat.vehicle.control import CascadedPID, PIDGains, pid_step
from aquachat.vehicle.dynamics import dynamics, kinetic_energy, potential_energy, rotation_matrix
from aquachat.vehicle.params import BlueROV2Params
from aquachat.vehicle.physics import Physics, SimulationDivergedError, VehicleState
from aquachat.vehicle.sim import (
    DEFAULT_WEIGHTS,
    CurrentModel,
    SimResult,
    TrackingTask,
    VehicleSpec,
    simulate,
)
from aquachat.vehicle.thrusters import ThrusterFault, ThrusterParams, thruster_power

__all__ = [
    "BlueROV2Params",
    "CascadedPID",
    "CurrentModel",
    "DEFAULT_WEIGHTS",
    "PIDGains",
    "Physics",
    "SimResult",
    "SimulationDivergedError",
    "ThrusterFault",
    "ThrusterParams",
    "TrackingTask",
    "VehicleSpec",
    "VehicleState",
    "dynamics",
    "kinetic_energy",
    "pid_step",
    "potential_energy",
    "rotation_matrix",
    "simulate",
    "thruster_power",
]
