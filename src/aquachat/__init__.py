"""aquachat: verified LLM-assisted multi-ROV net-pen inspection planning and simulation.

The Python API (:mod:`aquachat.api`) is re-exported here::

    import aquachat

    r = aquachat.plan("Inspect all fish nets", "paper-w0")
    m = aquachat.simulate(r.plan, "paper-w0", seed=1, config=aquachat.MissionConfig.quick())
    m.save("runs/demo")

Names are resolved on first use (PEP 562), so ``import aquachat`` and ``aquachat --help`` do not
load the planner, the simulator or the figures.
"""

from __future__ import annotations

from aquachat._lazy import lazy_exports

__version__ = "0.1.0"

#: Public name -> the module that defines it.
_EXPORTS: dict[str, str] = {
    "AquachatError": "aquachat.api",
    "InputError": "aquachat.api",
    "InstructionRefused": "aquachat.api",
    "InternalError": "aquachat.api",
    "MissionInfeasible": "aquachat.api",
    "MissionRun": "aquachat.api",
    "PlanRejected": "aquachat.api",
    "SavedRun": "aquachat.api",
    "load_scenario": "aquachat.api",
    "plan": "aquachat.api",
    "rerun": "aquachat.api",
    "simulate": "aquachat.api",
    "validate": "aquachat.api",
    "PlanResult": "aquachat.approaches.base",
    "MissionConfig": "aquachat.mission.config",
    "RunConfig": "aquachat.mission.config",
    "Plan": "aquachat.planning.plan",
    "ValidationReport": "aquachat.planning.validator",
    "Scenario": "aquachat.world.models",
}

__all__ = [
    "AquachatError",
    "InputError",
    "InstructionRefused",
    "InternalError",
    "MissionConfig",
    "MissionInfeasible",
    "MissionRun",
    "Plan",
    "PlanRejected",
    "PlanResult",
    "RunConfig",
    "SavedRun",
    "Scenario",
    "ValidationReport",
    "__version__",
    "load_scenario",
    "plan",
    "rerun",
    "simulate",
    "validate",
]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, globals())
