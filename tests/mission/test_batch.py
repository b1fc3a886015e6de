"""The batched fleet step (mission/batch.py) is the per-vehicle path's arithmetic: compiled
references equal the trajectory objects' samples bit for bit, and a mission flown batched
equals the same mission flown vehicle by vehicle (faults, detection, degraded ESC scaling and
replanning included)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from _worlds import three_cage_world  # tests/ is on sys.path (tests/conftest.py)
from aquachat.guidance.helix import HelixTrajectory
from aquachat.guidance.timing import TrapezoidalPolylineTrajectory
from aquachat.guidance.trajectory import HoldTrajectory, PolylineTrajectory, SequenceTrajectory
from aquachat.mission import executor
from aquachat.mission.batch import encode_trajectory, sample_encoded
from aquachat.mission.config import MissionConfig
from aquachat.mission.faults import parse_fault
from aquachat.mission.sequencing import TurnInPlace
from aquachat.planning.exact import plan_exact
from aquachat.world import Scenario


def _trajectories() -> list[object]:
    helix = HelixTrajectory(center=(3.0, -2.0), radius=3.0, z_top=-0.5, z_bottom=-4.0,
                            pitch=0.5, speed=0.25, theta0=1.1)
    down_cw = HelixTrajectory(center=(0.0, 0.0), radius=3.1, z_top=0.0, z_bottom=-2.5,
                              pitch=1.0, speed=0.4, direction="bottom-to-top", ccw=False,
                              theta0=-2.5)
    path = np.array([[0.0, 0.0, -1.0], [4.0, 3.0, -1.0], [4.0, 3.0, -3.0], [-2.0, 5.0, -2.0]])
    leg = TrapezoidalPolylineTrajectory(path, 0.5, 0.1, final_yaw=2.9, initial_yaw=-0.3)
    plain = TrapezoidalPolylineTrajectory(path[:2], 0.5, 0.1)
    vertical = TrapezoidalPolylineTrajectory(path[1:3], 0.5, 0.1, final_yaw=-3.0)
    point = TrapezoidalPolylineTrajectory(path[:1], 0.5, 0.1, final_yaw=1.0)
    short = TrapezoidalPolylineTrajectory(np.array([[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]]), 0.5, 0.1)
    turn = TurnInPlace(path[0], 3.0, -2.9, 4.0)
    return [HoldTrajectory((1.0, 2.0, -3.0), 0.7), helix, down_cw, leg, plain, vertical, point,
            short, turn, TurnInPlace(path[0], 0.0, 1.0, 0.0),
            SequenceTrajectory([turn, leg]), SequenceTrajectory([plain, helix])]


@pytest.mark.parametrize("k", range(12))
def test_compiled_reference_equals_the_objects_sample(k: int) -> None:
    traj = _trajectories()[k]
    prog = encode_trajectory(traj)
    assert prog is not None
    dur = float(traj.duration)
    times = np.concatenate([np.linspace(-1.0, dur + 2.0, 397), [0.0, dur, dur / 3.0]])
    if isinstance(traj, SequenceTrajectory):
        times = np.concatenate([times, traj.start_times])
    pos, vel = np.empty(3), np.empty(3)
    for t in times:
        p, v, yaw, rate = traj.sample(float(t))
        y2, r2 = sample_encoded(prog, float(t), pos, vel)
        assert np.array_equal(pos, np.asarray(p, float)), (t, pos, p)
        assert np.array_equal(vel, np.asarray(v, float)), (t, vel, v)
        assert (y2, r2) == (float(yaw), float(rate)), (t, y2, yaw, r2, rate)


def test_other_trajectories_are_sampled_by_their_objects() -> None:
    poly = PolylineTrajectory([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]], 0.5)
    assert encode_trajectory(poly) is None
    assert encode_trajectory(SequenceTrajectory([HoldTrajectory((0.0, 0.0, 0.0)), poly])) is None
    nested = SequenceTrajectory([SequenceTrajectory([HoldTrajectory((0.0, 0.0, 0.0))])])
    assert encode_trajectory(nested) is None


def _world() -> Scenario:
    return three_cage_world(3)


def _fly(batched: bool, monkeypatch: pytest.MonkeyPatch, faults: list[str]) -> object:
    monkeypatch.setattr(executor._Executor, "batched", batched)
    world = _world()
    plan = plan_exact(world).plan
    return executor.run_mission(world, plan, faults=[parse_fault(f) for f in faults],
                                rng=np.random.default_rng(3), config=MissionConfig.quick())


@pytest.mark.parametrize("faults", [[], ["ROV1:T2@25s", "ROV2:T3@30s:0.5"]])
def test_batched_mission_equals_the_per_vehicle_mission(monkeypatch: pytest.MonkeyPatch,
                                                        faults: list[str]) -> None:
    one = _fly(False, monkeypatch, faults)
    batch = _fly(True, monkeypatch, faults)
    assert batch.success == one.success and batch.failure == one.failure
    assert [(e.t, e.rov, e.kind) for e in batch.events] == [
        (e.t, e.rov, e.kind) for e in one.events]
    for rov, out in one.rovs.items():
        a, b = out.trace.sim, batch.rovs[rov].trace.sim
        for name in ("t", "position", "yaw", "body_velocity", "reference_position",
                     "reference_yaw", "thrust_cmd", "thrust", "tau_demand", "tau_achieved",
                     "health"):
            assert np.array_equal(getattr(a, name), getattr(b, name)), (rov, name)
        assert batch.rovs[rov].energy_wh == out.energy_wh
    if faults:
        kinds = {e.kind for e in batch.events}
        assert {"fault_detected", "replan"} <= kinds
        assert math.isfinite(batch.sim_time_s)


def test_a_divergence_inside_the_batch_is_the_per_vehicle_one(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """A shove of ROV2 at the 20 s progress step runs away a few steps later, inside the
    compiled steps: undone there, raised by Physics.step, handled as in the per-vehicle run."""
    from aquachat.vehicle.physics import Physics

    def fly(batched: bool) -> object:
        plants: list[Physics] = []

        def make(*args: object, **kwargs: object) -> Physics:
            plants.append(Physics(*args, **kwargs))  # the stock plant: the batch may fuse
            return plants[-1]

        def progress(t: float, total: float) -> None:
            if 20.0 <= t < 21.0:
                plants[0].disturbance_buffer[1, 0] = 4000.0  # N, held: a runaway in ~0.1 s

        monkeypatch.setattr(executor, "Physics", make)
        monkeypatch.setattr(executor._Executor, "batched", batched)
        world = _world()
        return executor.run_mission(world, plan_exact(world).plan, rng=np.random.default_rng(3),
                                    config=MissionConfig.quick(), progress=progress)

    one, batch = fly(False), fly(True)
    assert not batch.success and "diverged" in (batch.failure or "")
    assert batch.failure == one.failure
    assert [(e.t, e.rov, e.kind) for e in batch.events] == [
        (e.t, e.rov, e.kind) for e in one.events]
    assert batch.rovs["ROV2"].status == "stranded"
    for rov, out in one.rovs.items():
        assert np.array_equal(out.trace.sim.position, batch.rovs[rov].trace.sim.position)
