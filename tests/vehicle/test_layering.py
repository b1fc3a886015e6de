"""The plant owns its interfaces: no vehicle module imports a higher layer; kernels are public."""

from __future__ import annotations

import ast
import inspect
import subprocess
import sys
from pathlib import Path

import aquachat.vehicle as vehicle_pkg
from aquachat.vehicle import kernels

VEHICLE_DIR = Path(vehicle_pkg.__file__).parent
# the other aquachat packages: guidance and everything above it, and world (which the plant
# does not need either: the world schema keeps its own copy of K, checked by a test).
HIGHER = ("aquachat.guidance", "aquachat.planning", "aquachat.mission", "aquachat.world",
          "aquachat.viz", "aquachat.bench", "aquachat.llm", "aquachat.web", "aquachat.cli",
          "aquachat.api")


def _imported_modules(path: Path) -> set[str]:
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.add(node.module)
    return names


def test_no_vehicle_module_imports_a_higher_layer():
    files = sorted(VEHICLE_DIR.glob("*.py"))
    assert len(files) >= 10  # the scan really sees the package
    bad = {
        f.name: sorted(m for m in _imported_modules(f) if m.startswith(HIGHER) or m == "typer")
        for f in files
    }
    assert {k: v for k, v in bad.items() if v} == {}


def test_guidance_trajectories_implement_the_plants_protocol():
    from aquachat.guidance import HelixTrajectory, HoldTrajectory, Trajectory
    from aquachat.guidance.timing import TrapezoidalPolylineTrajectory
    from aquachat.guidance.trajectory import Trajectory as TrajectoryFromModule
    from aquachat.vehicle.reference import Trajectory as PlantTrajectory

    assert Trajectory is PlantTrajectory is TrajectoryFromModule
    assert isinstance(HelixTrajectory(), PlantTrajectory)
    assert isinstance(HoldTrajectory((0.0, 0.0, -1.0), duration=1.0), PlantTrajectory)
    timed = TrapezoidalPolylineTrajectory([[0.0, 0.0, -1.0], [1.0, 0.0, -1.0]], 0.5, 0.2)
    assert isinstance(timed, PlantTrajectory)
    assert not isinstance(object(), PlantTrajectory)


def test_guidance_import_does_not_load_numba_or_the_simulator():
    code = (
        "import sys, aquachat.guidance; "
        "print('numba' in sys.modules, 'aquachat.vehicle.sim' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_package_reexports_resolve_and_dynamics_stays_the_function():
    import aquachat.vehicle.dynamics  # noqa: F401  (binds the submodule on the package)
    from aquachat.vehicle.dynamics import dynamics

    assert vehicle_pkg.dynamics is dynamics
    for name in vehicle_pkg.__all__:
        assert getattr(vehicle_pkg, name) is not None


def test_shared_kernels_are_public_documented_and_defined_once():
    for name in ("dyn_row", "dyn_batch", "rk4_batch", "pid_kernel", "rotation_entries"):
        fn = getattr(kernels, name)
        assert name in kernels.__all__
        doc = fn.__doc__ or ""
        assert "Parameters" in doc or "(n, 6)" in doc, name
    # the one dynamics function: no other vehicle module defines a compiled dynamics row
    for f in VEHICLE_DIR.glob("*.py"):
        if f.name != "kernels.py":
            src = f.read_text(encoding="utf-8")
            assert "def dyn_row" not in src and "def _dyn_row" not in src, f.name
    # the wrappers call the kernels module's functions
    from aquachat.vehicle import control, physics, sim
    from aquachat.vehicle.dynamics import dynamics, rk4_step

    assert "pid_kernel(" in inspect.getsource(control.pid_step)
    assert "dyn_batch(" in inspect.getsource(dynamics)
    assert "rk4_batch(" in inspect.getsource(rk4_step)
    assert physics.rk4_batch is kernels.rk4_batch
    assert sim.pid_kernel is kernels.pid_kernel
