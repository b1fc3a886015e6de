r"""Deterministic instruction interpreter: operator text -> :class:`MissionIntent` (RULES.md §5).

This is the offline default interpreter (a language-model interpreter fills the same model).
It is a small, deterministic grammar: nothing is evaluated, no model is asked, and the same text
on the same world always gives the same intent. It works in four passes, each linear in the
length of the text, one module each (the words all passes know are in :mod:`.lexicon`):

1. **Lexer** (:mod:`.lexer`, :func:`tokenize`): lower-cased words, integers/decimals, ``%`` and
   punctuation. ``_`` separates (``cage_1`` reads as ``cage 1``), ``ROV1``/``Cage1`` split into
   noun and number.
2. **Chunker** (:mod:`.chunker`): noun phrases become references --
   cages (``cage 1``, ``Cage1``, ``cage_1``, ``cage one``, ``cages 1-3``, ``cages 1 to 3``,
   ``cages 1, 2 and 3``, ``cage 1 then cage 3``, ``all cages``, ``all five cages``,
   ``all fish nets``, ``the nets``, ``deep cages``, ``the rest``, ``the remaining (cages)``,
   ``the others``), ROVs (``ROV1``, ``ROV 1``, ``rov-1``, ``ROV1 and ROV2``, ``both ROVs``,
   ``each ROV``, ``any ROV``, pronouns ``it``/``its``/``they``), docking stations
   (``docking station 2``, ``station 2``, ``the station``), thrusters (``thruster 5``) and
   quantities (``50%``, ``50 percent``, ``1 m``).
3. **Tagger** (:mod:`.tagger`): every remaining word or fixed phrase gets a role from a closed
   lexicon (verb, negation, modal, "only", order word, battery word, ...). A word outside it is
   never dropped: the instruction is refused, naming the words that were not understood.
   Greetings and politeness ("please", "could you") are in the lexicon as fillers.
4. **Clauses** (:mod:`.sentences`, :mod:`.clauses`, :mod:`.conditions`): sentences split at
   ``. ; ! ?``, clauses at ``,`` / ``and`` / ``but`` / ``then`` (list commas inside a reference
   are already gone). Each clause is read for its subject ROV,
   cages, negation, modality, "only", order, battery cap, depth limit, condition, by the
   clause handlers; :mod:`.reader` drives the passes and :mod:`.builder` completes the intent.

Semantics (the decisions this interpreter makes)
------------------------------------------------
* **Cages to inspect**: the union of the cages named by imperative clauses without an ROV
  subject ("Inspect cage 2 and cage 4 only", "Inspect all fish nets", also "Inspect cages 1-3
  with ROV1" and its elliptical continuation ", cage 5 with ROV2"), minus the exceptions
  ("except cage 3", "skip cage 3", "ignore cage 3", "but not cage 3"); when no clause names
  the mission's cages, all cages of the world (RULES §5 default) -- except when *every* ROV
  got an exact list (or is idle) and no "the rest": then the union of those lists, with a note
  naming the cages left out. An intent with no cage left is refused.
* **Assignments**: "ROVk inspects / to inspect / is assigned / is responsible for X" and
  "Assign ROVk to X", "Use ROVk for X", "X with/by ROVk" give ROVk the cages X. They are
  *exclusive* (ROVk inspects exactly X) unless phrased as a requirement with a modal verb
  ("ROV1 must/should/has to/needs to inspect cage 3" -> ROV1 inspects at least cage 3) and no
  "only"/"exactly". "Only ROV1 inspects cage 1" makes cage 1 ROV1's (non-exclusive).
  A permission ("ROV1 may/can inspect cage 3") adds no constraint (a note says so) unless it has
  "only" or "except". "the rest" / "the remaining" / "the others" resolve, after all clauses,
  to the cages to inspect minus those named in the other assignments.
* **Order**: "then", "followed by" inside a cage list, "first", or an order adverb
  ("sequentially", "in order", "in this order", "in sequence", "one after another") make an
  assignment ordered. An order adverb at the end of a sentence whose clauses are several
  assignments, none with an order word of its own, applies to *all* of them: so in
  "Assign ROV1 to inspect Cage1, Cage3 and ROV2 to inspect Cage2, Cage4, Cage5 sequentially"
  both ROVs keep their listed order (CASES.md case 2 lists ROV1's cages as "cage_1 then cage_3"
  too). An order among cages with no ROV to keep it cannot be expressed and is refused, except
  in a world with a single ROV. "then" between clauses of different ROVs adds no constraint
  (ROVs work in parallel): a note says so.
* **Exclusions**: "ROVk must not / should not / never / doesn't inspect X", "ROVk skips X",
  "X must not be inspected by ROVk" -> forbidden; without an ROV -> X is not inspected.
* **Idle ROVs**: "ROVk stays/remains idle", "ROVk is not used", "don't use ROVk",
  "without ROVk", "keep ROVk docked"; "Use only ROVk" / "ROVk alone" / "using ROVk" (a set of
  users named for the whole mission) make every other ROV idle.
* **Battery cap**: a percentage with a battery word or a cap word ("under 50% battery",
  "with at most 50 % battery", "as if the batteries were at 50%", "50% battery constraint for
  each ROV") caps the usable start battery of the ROVs of that clause (all ROVs when none is
  named). A *minimum* ("keep above 30%") changes a rule and is refused.
* **Depth**: a net is *deep* when its bottom is deeper than :data:`DEEP_NET_DEPTH_M` (5 m,
  the default net bottom z = -5). "skip deep cages" / "must not inspect deep cages" /
  "only shallow cages" for an ROV -> ``max_net_depth[ROV] = 5.0``; "not deeper than 7 m"
  -> 7.0. Without any ROV in the sentence, deep cages are left out of the mission.
* **Conditions**: "If ROV2 has a failed vertical thruster, skip deep cages and assign
  accordingly". A condition (if / when / in case / unless) governs the clauses after it in its
  sentence, or, when it ends the sentence ("skip deep cages if ROV2 has ..."), the one clause
  before it; a restrictive consequence without its own ROV (skip, avoid, not inspect, stay idle,
  depth) applies to the ROV(s) the condition names. The condition is evaluated on the world:
  thruster conditions (failed / faulty / broken ... [vertical | horizontal] thruster(s),
  thruster N) use the ROV's failed thrusters, *vertical* meaning a thruster whose heave row of
  K dominates (:func:`vertical_thrusters`: 5 and 6 on the BlueROV2); battery conditions
  ("battery below 50%") its battery. When the condition is false the consequence is **not**
  applied and :func:`interpret_with_notes` says so in a note (e.g. in W0, where ROV2's
  thrusters 5 and 6 are healthy). "any ROV" / "an ROV" applies per ROV. A statement of fact
  without "if" ("ROV2 has a failed vertical thruster, so ...") that the world contradicts is
  refused.
* **Docking words** ("and dock", "then return to the station", "with intermediate docking if
  needed") add no constraint: every plan ends docked and intermediate dockings follow the
  battery rule. Forbidding docking ("skip docking", "don't dock", "without docking") and
  naming a particular station ("dock at docking station 2": the mission intent cannot express
  it) are refused.
* **Continuations**: a clause without its own ROV continues the previous clause's ROV when it
  starts with a modal, a negation, a 3rd-person verb ("..., and docks"), or a bare verb under
  the previous clause's modal or "to" ("ROV1 should inspect cage 1, then dock, then inspect
  cage 3" -> ROV1 at least cage_1 then cage_3); a clause of bare cages ("..., nor cage 2")
  keeps the previous clause's polarity and modality.
* **Capability**: an ROV given cages (or "used" for the mission) must keep 4-DOF control
  (:func:`aquachat.planning.controllability.is_capable`, RULES §3.6), else the instruction is
  refused ("use ROV1 even though its thrusters failed" is accepted when ROV1 is still capable).
* **Refusals** (:class:`IntentError`, one line): names the world lacks (cage 9, ROV7,
  docking station 5), requests to break a rule ("ignore the battery rule", "regardless of
  battery", "inspect at 1 m", "use the fast method", a helix direction, "keep the battery
  above 30%"), contradictions (via :meth:`MissionIntent.problems`: the same cage to two ROVs,
  "inspect only cage 2" + "ROV1 inspects cage 3", idle and assigned), a choice ("cage 1 or
  cage 2"), an order with no ROV to keep it, dangling modifiers ("except" with nothing after,
  "below" with no number), text it cannot understand (naming the words, with what it did
  understand, and "did you mean: <the reading without them>?" when that reads), empty text,
  and text over :data:`MAX_INSTRUCTION_CHARS`.

Precision first (issue 9): what the vehicles do is what was read
-----------------------------------------------------------------
* **"only" never widens**: "only ROVk" / "ROVk alone" / "use only ROVk" / "... exclusively
  with ROVk" with named cages and no permission word ("Use only ROV1 for cages 2 and 4",
  "Only ROV1 should inspect cage 2 and cage 4") make those cages the mission and ROVk its one
  vehicle; "nothing else" / "no other cages" ("Send ROV2 to check cage_1 and cage_5, nothing
  else") make the mission exactly the cages named. "only" after the subject keeps its reading
  as the ROV's exact list ("ROV1 only inspects cage 1", "ROV1 should inspect only cage 3"), and
  a permission stays one ("Only ROV1 may inspect cage 1": cage 1 is ROV1's among all cages).
* **Fragments a comma cuts off** are re-attached (:func:`.sentences.merge_fragments`): an
  exception before its clause ("Apart from cage 2, inspect all nets"), one after it ("Inspect
  cages 2-5, except cage 3"), an agent phrase (", with ROV1", ", using ROV1 exclusively"), an
  addressed ROV ("ROV2, inspect cage 4"); "all cages but cage 5" is an exception, not a clause
  break; a clause of politeness alone (", please") is dropped.
* **Ranks from the world's geometry** (:mod:`.ranking`): "the first three cages", "the last two
  pens" (by number), "the two cages nearest to ROV1", "the cage closest to docking station 2",
  "ROV1 takes the two nearest cages" (nearest to the clause's ROV), "nearest to it" --
  horizontal distance from the ROV's start or the station to each cage centre. No number ("the
  nearest cages"), no anchor ("inspect the nearest cage"), several stations ("the station"), or
  a tie at the cut are refused, naming the tied cages.
* **"its partner" / "the other ROV"** is the one ROV not named last; with three or more ROVs it
  is refused as ambiguous, naming the candidates. "ROV2 and ROV3 the rest" shares the rest
  between them (no other ROV may inspect it); "the remaining two" must be two.
* **Workload words** ("most", "the majority", "evenly", "share", "split", "balance") ask for a
  share the intent cannot state: refused with an explicit split as a suggestion. Vague
  quantities ("some", "a few", "several") are refused too.
* **Order across sentences**: "ROV1 inspects cage 1. Then it inspects cage 4." orders ROV1's
  cages ("then" / "after that" before a clause of an ROV already given cages); "before" joins
  an ordered list ("cage 5 before cage 4").
* **Vehicles named explicitly** ("with all three vehicles", "using both robots", "ROV1 and
  ROV3") are checked for 4-DOF control like a single ROV.
* **Explain** (:func:`explain`): which words produced which part of the intent, as
  :class:`ExplainedSpan` s (``aquachat plan --explain``).
"""

from __future__ import annotations

from aquachat.planning.interpret.conditions import vertical_thrusters
from aquachat.planning.interpret.context import DEEP_NET_DEPTH_M
from aquachat.planning.interpret.explain import ExplainedSpan
from aquachat.planning.interpret.lexer import Token, tokenize
from aquachat.planning.interpret.lexicon import LEXICON
from aquachat.planning.interpret.reader import (
    MAX_INSTRUCTION_CHARS,
    InterpretResult,
    describe_intent,
    explain,
    interpret,
    interpret_with_notes,
)

__all__ = [
    "DEEP_NET_DEPTH_M",
    "MAX_INSTRUCTION_CHARS",
    "InterpretResult",
    "Token",
    "ExplainedSpan",
    "describe_intent",
    "explain",
    "interpret",
    "interpret_with_notes",
    "tokenize",
    "vertical_thrusters",
]

#: the tagger's phrase table under its former name (the property tests build a vocabulary of it)
_LEXICON = LEXICON
