"""Experiments: the paper's tables and ours as versioned, resumable, parallel sweeps.

:mod:`~aquachat.bench.experiments.registry` names the experiments (``paper-prompts-v1`` ...),
each a list of cases (world, instruction, checker); :mod:`~.checkers` encode CASES.md's "a
correct plan" column on top of the validator; :mod:`~.runner` turns a sweep into jobs and rows;
:mod:`~.executors` runs the jobs (serial, local pool, Ray); :mod:`~.records` keeps the rows
(JSON Lines, resumable) and transcripts; :mod:`~.report` aggregates rows into tables beside the
paper's figures (Markdown, CSV). ``aquachat bench run`` and ``aquachat bench experiments`` are
the command line over it.
"""

from __future__ import annotations

from aquachat.bench.experiments.registry import (
    EXPERIMENTS,
    Experiment,
    ExperimentCase,
    get_experiment,
)
from aquachat.bench.experiments.runner import Job, SweepResult, plan_jobs, run_job, run_sweep

__all__ = [
    "EXPERIMENTS",
    "Experiment",
    "ExperimentCase",
    "Job",
    "SweepResult",
    "get_experiment",
    "plan_jobs",
    "run_job",
    "run_sweep",
]
