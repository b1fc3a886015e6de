"""``aquachat bench fleet``: the N-ROV farms, the JSON records, and that warm-up and numba's cache
leave a seeded run unchanged."""

from __future__ import annotations

import hashlib
import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from aquachat.bench.fleet import fleet_intent, fleet_scenario
from aquachat.cli import app
from aquachat.mission import warmup
from aquachat.mission.config import MissionConfig
from aquachat.mission.executor import MissionResult, run_mission
from aquachat.planning.exact import plan_exact
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import InspectNet
from aquachat.planning.validator import validate_plan

KEYS_TYPES = {"rovs": int, "cages": int, "realtime_factor": float, "startup_s": float,
              "wall_s": float, "cpu_s": float, "sim_s": float, "plan_s": float,
              "rovs_inspecting": int,
              "success": bool}


def test_bench_fleet_json_records() -> None:
    got = CliRunner().invoke(app, ["bench", "fleet", "--rovs", "2", "--quick", "--no-compile",
                                   "--json"])
    assert got.exit_code == 0, got.output
    rows = json.loads(got.output)
    assert len(rows) == 1
    r = rows[0]
    for key, kind in KEYS_TYPES.items():
        assert isinstance(r[key], kind), (key, r[key])
    assert r["compile_s"] is None  # --no-compile
    assert r["rovs"] == r["rovs_inspecting"] == 2
    assert r["success"] is True and r["failure"] is None
    assert r["min_separation_m"] >= 2.0
    assert r["realtime_factor"] == pytest.approx(r["sim_s"] / r["wall_s"])


def test_bench_fleet_refuses_bad_sizes() -> None:
    for bad in ("two", "0", ""):
        got = CliRunner().invoke(app, ["bench", "fleet", "--rovs", bad, "--no-compile"])
        assert got.exit_code == 2, (bad, got.output)


@pytest.mark.parametrize("n", [1, 2, 6, 20])
def test_fleet_farms_are_well_spaced_and_plan_valid(n: int) -> None:
    world = fleet_scenario(n)  # the world's geometry checks ran on construction
    assert len(world.rovs) == len(world.cages) == n
    starts = [np.asarray(r.position) for r in world.rovs]
    for a, b in itertools.combinations(starts, 2):
        assert np.linalg.norm(a - b) >= 4.0 - 1e-9
    intent = fleet_intent(world)
    planned = plan_exact(world, intent, time_limit_s=5.0)
    assert validate_plan(planned.plan, world, intent).valid
    busy = [p for p in planned.plan.rovs.values() if any(isinstance(a, InspectNet)
                                                         for a in p.actions)]
    assert len(busy) == n  # one cage per ROV: the whole fleet works


def _fly(seed: int) -> MissionResult:
    world = fleet_scenario(2)
    intent = MissionIntent.inspect_all(world)
    plan = plan_exact(world, intent).plan
    return run_mission(world, plan, intent=intent, rng=np.random.default_rng(seed),
                       config=MissionConfig.quick())


def _digest(result: MissionResult) -> str:
    h = hashlib.sha256()
    for rov_id, o in result.rovs.items():
        h.update(rov_id.encode())
        for arr in (o.trace.sim.t, o.trace.sim.position, o.trace.sim.thrust, o.trace.battery_pct):
            h.update(np.ascontiguousarray(arr).tobytes())
    return h.hexdigest()


def test_warm_up_leaves_a_seeded_run_unchanged() -> None:
    before = _digest(_fly(3))
    warmup._WARMED.clear()  # force the warm-up to fly again between the two runs
    assert warmup.warm_up_kernels(MissionConfig.quick()) > 0.0
    assert warmup.warm_up_kernels(MissionConfig.quick()) == 0.0  # once per process
    assert _digest(_fly(3)) == before


_SUBPROCESS_DIGEST = """
import hashlib
import numpy as np
from aquachat.bench.fleet import fleet_intent, fleet_scenario
from aquachat.mission.config import MissionConfig
from aquachat.mission.executor import run_mission
from aquachat.planning.exact import plan_exact
from aquachat.planning.intent import MissionIntent
from aquachat.planning.plan import InspectNet

world = fleet_scenario(2)
intent = MissionIntent.inspect_all(world)
result = run_mission(world, plan_exact(world, intent).plan, intent=intent,
                     rng=np.random.default_rng(3), config=MissionConfig.quick())
h = hashlib.sha256()
for rov_id, o in result.rovs.items():
    h.update(rov_id.encode())
    for arr in (o.trace.sim.t, o.trace.sim.position, o.trace.sim.thrust, o.trace.battery_pct):
        h.update(np.ascontiguousarray(arr).tobytes())
print(h.hexdigest())
"""
"""What :func:`_digest` of :func:`_fly` computes, in a fresh interpreter (kept in step by hand)."""


@pytest.mark.slow
def test_freshly_compiled_kernels_give_the_cached_kernels_run(tmp_path: Path) -> None:
    """A fresh interpreter with an empty numba cache (compiling every kernel) flies the same
    bytes as this process's cached kernels."""
    here = _digest(_fly(3))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "numba"))
    out = subprocess.run([sys.executable, "-c", _SUBPROCESS_DIGEST], env=env, check=True,
                         capture_output=True, text=True, timeout=600)
    assert out.stdout.strip().splitlines()[-1] == here
    assert any((tmp_path / "numba").rglob("*.nbi"))  # it compiled and cached
