"""aquachat.vehicle: BlueROV2 6-DOF dynamics, thrusters, cascaded PID and the simulation loop.

Layers (like dm_control): :class:`Physics` (state, the one dynamics function, RK4, divergence
check) -> :class:`TrackingTask` (trajectory reference, PID, allocation) -> :func:`simulate`
(steps all vehicles, returns :class:`SimResult` objects). Users see the scenario frame
(x east, y north, z up); NED/body are internal (:mod:`aquachat.vehicle.frames`).

* :mod:`~aquachat.vehicle.reference` -- the :class:`Trajectory` protocol the task layer tracks
  (implemented by :mod:`aquachat.guidance`); the vehicle package imports no higher layer.
* :mod:`~aquachat.vehicle.kernels` -- the compiled kernels shared by the modules (dynamics row,
  RK4, rotation, PID), with their array layouts.

Names are re-exported lazily (PEP 562), so importing a light module such as
:mod:`aquachat.vehicle.reference` (as :mod:`aquachat.guidance` does) does not pay for numba and the
simulator until a name that needs them is used.
"""

from __future__ import annotations

import importlib
import sys
import types
from typing import Any

from aquachat._lazy import lazy_exports

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    "CascadedPID": "aquachat.vehicle.control",
    "PIDGains": "aquachat.vehicle.control",
    "pid_step": "aquachat.vehicle.control",
    "dynamics": "aquachat.vehicle.dynamics",
    "kinetic_energy": "aquachat.vehicle.dynamics",
    "potential_energy": "aquachat.vehicle.dynamics",
    "rotation_matrix": "aquachat.vehicle.dynamics",
    "BlueROV2Params": "aquachat.vehicle.params",
    "Physics": "aquachat.vehicle.physics",
    "SimulationDivergedError": "aquachat.vehicle.physics",
    "VehicleState": "aquachat.vehicle.physics",
    "Trajectory": "aquachat.vehicle.reference",
    "TrajectorySample": "aquachat.vehicle.reference",
    "DEFAULT_WEIGHTS": "aquachat.vehicle.sim",
    "CurrentModel": "aquachat.vehicle.sim",
    "SimResult": "aquachat.vehicle.sim",
    "TrackingTask": "aquachat.vehicle.sim",
    "VehicleSpec": "aquachat.vehicle.sim",
    "simulate": "aquachat.vehicle.sim",
    "ThrusterFault": "aquachat.vehicle.thrusters",
    "ThrusterParams": "aquachat.vehicle.thrusters",
    "thruster_power": "aquachat.vehicle.thrusters",
}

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
    "Trajectory",
    "TrajectorySample",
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


class _VehiclePackage(types.ModuleType):
    """The package module, so that ``aquachat.vehicle.dynamics`` stays the re-exported function.

    ``dynamics`` names both a submodule and its function. An eager ``from ... import dynamics``
    rebinds the attribute to the function after the import system has set it to the submodule;
    with lazy re-exports the import system may set it at any time, so the attribute is a
    property that always answers the function (``from aquachat.vehicle.dynamics import ...``
    reads ``sys.modules`` and is unaffected).
    """

    @property
    def dynamics(self) -> Any:
        return importlib.import_module("aquachat.vehicle.dynamics").dynamics

    @dynamics.setter
    def dynamics(self, value: Any) -> None:
        pass  # the import system binding the submodule; the function stays the attribute


sys.modules[__name__].__class__ = _VehiclePackage


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
