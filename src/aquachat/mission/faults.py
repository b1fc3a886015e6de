"""Thruster faults of a mission: specs, the ``--fault`` grammar, faults declared by a scenario.

Grammar of one fault (CLI ``--fault``, case-insensitive, no spaces)::

    fault   := rov ":" "T" thruster "@" time ["s"] [":" health]
    rov     := "ROV" <positive integer>          e.g. ROV2
    thruster:= 1..6                              e.g. T2
    time    := non-negative decimal number, s    e.g. 120 or 120.5
    health  := decimal in [0, 1] | "fail" | "degrade"

``ROV2:T2@120s`` fails thruster 2 of ROV2 at t = 120 s (health 0); ``ROV1:T4@300s:0.5`` degrades
thruster 4 of ROV1 to half its effectiveness (it delivers half of what it is commanded, so half its
thrust range, the paper's ``u_min d <= u <= u_max d``); ``degrade`` means health
:data:`DEGRADE_HEALTH` (0.5), ``fail`` health 0. The string is matched by one regular expression;
nothing is evaluated.

Faults declared by the scenario (an ROV's ``faulty_thrusters`` and ``health``) are present from
t = 0 and *known to the operator*: the executor tells the fault detector about them at start
(:func:`scenario_faults` returns them with ``known=True``), while injected faults (``known=False``)
must be found by the detector.
"""

from __future__ import annotations

import math
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from aquachat.vehicle.thruster_config import N_THRUSTERS
from aquachat.vehicle.thrusters import ThrusterFault
from aquachat.world.models import Scenario

__all__ = [
    "DEGRADE_HEALTH",
    "FAULT_GRAMMAR",
    "FaultSpec",
    "FaultSpecError",
    "check_faults",
    "parse_fault",
    "parse_faults",
    "scenario_faults",
]

DEGRADE_HEALTH: float = 0.5
"""Health factor of the keyword ``degrade``."""

FAULT_GRAMMAR: str = "ROV<k>:T<1-6>@<time>s[:<health 0..1>|:fail|:degrade]"
"""One-line summary of the ``--fault`` grammar (for help texts and error messages)."""

_FAULT_RE = re.compile(
    r"^(?P<rov>ROV[1-9][0-9]*):T(?P<thr>[0-9]+)@(?P<time>[0-9]+(?:\.[0-9]*)?|\.[0-9]+)S?"
    r"(?::(?P<health>[0-9]*\.?[0-9]+|FAIL|DEGRADE))?$",
    re.IGNORECASE,
)


class FaultSpecError(ValueError):
    """A fault string or spec is malformed; the message names the field, the value and the limit."""


@dataclass(frozen=True)
class FaultSpec:
    """A thruster fault of one ROV, starting at a given simulated time.

    Attributes
    ----------
    rov : str
        ROV id, ``ROV<k>``.
    thruster : int
        Thruster number, 1..6.
    at_s : float
        Onset, s of simulated mission time (>= 0).
    health : float
        Health factor from the onset on, in [0, 1] (0 = failed).
    known : bool
        The operator knows the fault from the start (scenario-declared): the detector is told,
        it need not find it.
    """

    rov: str
    thruster: int
    at_s: float = 0.0
    health: float = 0.0
    known: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.rov, str) or not re.fullmatch(r"ROV[1-9][0-9]*", self.rov):
            raise FaultSpecError(f"FaultSpec.rov = {self.rov!r}: must look like 'ROV<k>'")
        if isinstance(self.thruster, bool) or int(self.thruster) != self.thruster or not (
            1 <= self.thruster <= N_THRUSTERS
        ):
            raise FaultSpecError(
                f"FaultSpec.thruster = {self.thruster!r}: outside the limit 1..{N_THRUSTERS}"
            )
        object.__setattr__(self, "thruster", int(self.thruster))
        if not math.isfinite(self.at_s) or self.at_s < 0.0:
            raise FaultSpecError(f"FaultSpec.at_s = {self.at_s!r}: must be finite and >= 0 s")
        if not math.isfinite(self.health) or not 0.0 <= self.health <= 1.0:
            raise FaultSpecError(f"FaultSpec.health = {self.health!r}: outside the limit [0, 1]")

    @property
    def index(self) -> int:
        """0-based thruster column."""
        return self.thruster - 1

    @property
    def is_failure(self) -> bool:
        """True when the thruster is lost completely (health 0)."""
        return self.health == 0.0

    def to_thruster_fault(self) -> ThrusterFault:
        """The vehicle-layer fault (thruster, onset, health)."""
        return ThrusterFault(self.thruster, self.at_s, self.health)

    def to_text(self) -> str:
        """The grammar string that parses back to this spec (``known`` is not written)."""
        return f"{self.rov}:T{self.thruster}@{self.at_s:g}s:{self.health:g}"


def parse_fault(text: str) -> FaultSpec:
    """Read one fault string (see the module docstring for the grammar).

    Raises
    ------
    FaultSpecError
        Names the part that is wrong, its value and the limit.
    """
    if not isinstance(text, str):
        raise FaultSpecError(f"fault must be a string like 'ROV2:T2@120s', got {text!r}")
    s = text.strip()
    m = _FAULT_RE.match(s)
    if m is None:
        raise FaultSpecError(f"fault {text!r}: does not match {FAULT_GRAMMAR} (e.g. ROV2:T2@120s)")
    rov = "ROV" + m.group("rov")[3:]
    thr = int(m.group("thr"))
    if not 1 <= thr <= N_THRUSTERS:
        raise FaultSpecError(f"fault {text!r}: thruster T{thr} is outside the limit 1..6")
    at = float(m.group("time"))
    h = m.group("health")
    if h is None or h.lower() == "fail":
        health = 0.0
    elif h.lower() == "degrade":
        health = DEGRADE_HEALTH
    else:
        health = float(h)
        if not 0.0 <= health <= 1.0:
            raise FaultSpecError(f"fault {text!r}: health {health:g} is outside the limit [0, 1]")
    return FaultSpec(rov, thr, at, health)


def parse_faults(texts: Iterable[str]) -> tuple[FaultSpec, ...]:
    """Read several fault strings, in order."""
    return tuple(parse_fault(t) for t in texts)


def scenario_faults(scenario: Scenario) -> tuple[FaultSpec, ...]:
    """Faults a scenario declares (faulty thrusters, health < 1), at t = 0 with ``known=True``."""
    out: list[FaultSpec] = []
    for rov in scenario.rovs:
        for j, d in enumerate(rov.health_factors):
            if d < 1.0:
                out.append(FaultSpec(rov.id, j + 1, 0.0, float(d), known=True))
    return tuple(out)


def check_faults(faults: Sequence[FaultSpec], scenario: Scenario) -> tuple[FaultSpec, ...]:
    """Check that every fault names an ROV of the world; returns them sorted by onset.

    Raises
    ------
    FaultSpecError
        A fault names an unknown ROV (lists the known ones).
    """
    for k, f in enumerate(faults):
        if not isinstance(f, FaultSpec):
            raise FaultSpecError(f"faults[{k}] = {f!r}: must be a FaultSpec")
        if f.rov not in scenario.rov_by_id:
            raise FaultSpecError(
                f"faults[{k}].rov = {f.rov!r}: not an ROV of scenario {scenario.id!r} "
                f"(known: {', '.join(scenario.rov_ids)})"
            )
    return tuple(sorted(faults, key=lambda f: (f.at_s, f.rov, f.thruster)))
