"""Bounded reading of a run folder's Parquet parts: the input limit policy of
:mod:`aquachat._input` (regular files, a byte limit, a clear error; exit 2 from the CLI)."""

from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from test_executor import tiny_plan  # tests/mission is on sys.path
from typer.testing import CliRunner
from worlds import tiny_world

from aquachat import api
from aquachat._input import MIB, input_size_limit
from aquachat.cli import app
from aquachat.mission.config import MissionConfig
from aquachat.mission.records import (
    DEFAULT_COLUMNS,
    MAX_PARQUET_EXPANSION,
    _string_values,
    read_parquet_part,
    read_run,
)

runner = CliRunner()


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    world = tiny_world()
    out = tmp_path_factory.mktemp("bounds") / "run"
    api.simulate(tiny_plan(world), world, config=MissionConfig.quick(), seed=3, out=out)
    return out


def _largest_part(run_dir: Path) -> tuple[Path, int]:
    rec = read_run(run_dir)
    parts = [p for rov in rec.rov_ids for p in rec.parts(rov)]
    part = max(parts, key=lambda p: p.stat().st_size)
    return part, part.stat().st_size


def _copy(run_dir: Path, to: Path) -> Path:
    shutil.copytree(run_dir, to)
    return to


def test_a_part_exactly_at_the_limit_is_read_one_byte_over_is_refused(run_dir: Path) -> None:
    part, size = _largest_part(run_dir)
    table = read_parquet_part(part, max_bytes=size)
    assert table.num_rows > 0 and table.column_names == list(DEFAULT_COLUMNS)
    with pytest.raises(ValueError) as info:
        read_parquet_part(part, max_bytes=size - 1)
    message = str(info.value)
    assert message.startswith(f"cannot read time-series part {part}: ")
    assert f"size {size:,} bytes" in message and f"limit of {size - 1:,} bytes" in message
    assert "--max-input-mb" in message
    # the folder reader applies the limit in force to every part before anything is read
    with input_size_limit(size):
        ts = read_run(run_dir).timeseries(part.parent.name)
        assert ts["t"].size >= table.num_rows
    with input_size_limit(size - 1), pytest.raises(ValueError, match="time-series part"):
        read_run(run_dir)


def test_rerun_exits_2_naming_the_part_over_the_limit(run_dir: Path, tmp_path: Path) -> None:
    part, size = _largest_part(run_dir)
    at_limit = runner.invoke(app, ["rerun", str(run_dir), "--out", str(tmp_path / "ok"),
                                   "--no-figures", "--max-input-mb", repr(size / MIB)])
    assert at_limit.exit_code == 0, at_limit.output
    over = runner.invoke(app, ["rerun", str(run_dir), "--out", str(tmp_path / "no"),
                               "--no-figures", "--max-input-mb", repr((size - 1) / MIB)])
    assert over.exit_code == 2, over.output
    assert f"time-series part {part}" in over.stderr
    assert f"size {size:,} bytes" in over.stderr and f"{size - 1:,} bytes" in over.stderr
    assert "Traceback" not in over.output
    assert not (tmp_path / "no").exists()  # refused before anything was flown


def test_parts_that_are_not_regular_files_are_refused(run_dir: Path, tmp_path: Path) -> None:
    d = _copy(run_dir, tmp_path / "folder")
    (d / "timeseries" / "ROV1" / "part-99999.parquet").mkdir()
    with pytest.raises(ValueError, match="it is a folder, not a regular file"):
        read_run(d)
    d = _copy(run_dir, tmp_path / "fifo")
    fifo = d / "timeseries" / "ROV2" / "part-99999.parquet"
    os.mkfifo(fifo)
    with pytest.raises(ValueError, match=r"a pipe \(FIFO\), not a regular file"):
        read_run(d)  # opened without blocking, never read
    d = _copy(run_dir, tmp_path / "device")
    (d / "timeseries" / "ROV2" / "part-99999.parquet").symlink_to("/dev/zero")
    with pytest.raises(ValueError, match="character device"):
        read_run(d)


def test_a_small_part_that_declares_a_huge_decoded_size_is_refused(tmp_path: Path) -> None:
    n = 3_000_000  # one constant column: a few kB on disk, 24 MB decoded
    path = tmp_path / "part-00000.parquet"
    pq.write_table(pa.table({"t": np.zeros(n)}), path)
    size = path.stat().st_size
    assert size < 100_000
    with pytest.raises(ValueError) as info:
        read_parquet_part(path, max_bytes=MIB)
    assert f"declares {8 * n:,} bytes of decoded data" in str(info.value)
    assert f"{MAX_PARQUET_EXPANSION} x the input size limit of {MIB:,} bytes" in str(info.value)
    assert read_parquet_part(path, max_bytes=2 * MIB).num_rows == n  # 24 MB <= 16 x 2 MiB


def test_a_part_that_is_not_parquet_is_refused_with_its_name(run_dir: Path,
                                                             tmp_path: Path) -> None:
    d = _copy(run_dir, tmp_path / "broken")
    part = read_run(d).parts("ROV1")[0]
    part.write_bytes(b"PAR1" + bytes(200) + b"PAR1")
    rec = read_run(d)  # the size and kind are fine
    with pytest.raises(ValueError, match=rf"time-series part {part}: not a readable Parquet"):
        rec.timeseries("ROV1")


def test_string_columns_read_the_same_dictionary_encoded(run_dir: Path, tmp_path: Path) -> None:
    """Strings are decoded once per dictionary entry; the values are those written, nulls
    included (a part written by another tool)."""
    ts = read_run(run_dir).timeseries("ROV1")
    assert ts["phase"].dtype == object and {"transit", "inspect"} <= set(ts["phase"])
    path = tmp_path / "p.parquet"
    pq.write_table(pa.table({"s": pa.array(["a", None, "b", "a"])}), path)
    col = read_parquet_part(path).column("s")
    assert list(_string_values(col)) == ["a", None, "b", "a"]
