"""The interpreter's closed vocabulary: the words the chunker and the tagger know.

Everything an instruction may say is listed here, so extending the interpreter to a new paraphrase
usually means adding a phrase to :data:`ROLE_PHRASES` (the tagger, pass 3) or a noun to one of the
chunker's word sets (pass 2). A word in no list is never dropped: the instruction is refused,
naming the word.

Roles (what a word or fixed phrase of :data:`ROLE_PHRASES` means to the clause handlers)
-----------------------------------------------------------------------------------------
``INSPECT`` inspect verbs; ``ASSIGN`` assign/let/have; ``USE`` use/employ; ``WITH`` / ``FOR`` /
``TO`` the prepositions that introduce an agent; ``IDLE`` stay idle/docked/unused; ``BE`` copulas
and stay/keep/leave; ``DOCK`` dock/return/recharge; ``NEG`` negation; ``SKIP`` skip/avoid/exclude;
``MODAL`` a requirement (must, should, has to); ``PERMIT`` a permission (may, can); ``ONLY``
only/exactly; ``ALONE`` alone/by itself; ``ORDER`` an order word or adverb; ``UNORDERED`` "in any
order"; ``EXCEPT`` except/but not; ``IF`` / ``UNLESS`` a condition; ``DESPITE`` even though;
``BREAK`` a request to break a rule; ``RULE`` rule/constraint; ``BATTERY`` battery words;
``CMP_MAX`` / ``CMP_LE`` / ``CMP_MIN`` / ``CMP_GE`` comparisons; ``ASIF`` "as if", "start with";
``THRUSTER`` / ``FAILED`` / ``HEALTHY`` / ``VERTICAL`` / ``HORIZONTAL`` thruster-state words;
``DEPTH``; ``DISTANCE``; ``METHOD``; ``DIRECTION`` (both always refused); ``CONJ`` clause
conjunctions; ``FILLER`` politeness, hedges and words that add nothing; ``WORKLOAD`` a share of
the work ("most", "evenly": refused); ``VAGUE`` a quantity of cages that names none ("some":
refused). A phrase listed under several roles
gets the first in :data:`ROLE_PRECEDENCE`.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from types import MappingProxyType

__all__ = [
    "CAGE_NOUNS_PLURAL",
    "CAGE_NOUNS_SINGULAR",
    "CLAUSE_SPLIT_PHRASES",
    "ID_MARKS",
    "IGNORE_VERBS",
    "LEXICON",
    "LONGEST_PHRASE_WORDS",
    "NUMBER_WORDS",
    "PRONOUNS",
    "QUANTITY_UNITS",
    "RANGE_WORDS",
    "ROLE_PHRASES",
    "ROLE_PRECEDENCE",
    "ROV_NOUNS_PLURAL",
    "ROV_NOUNS_SINGULAR",
    "SEQUENCE_ORDER_WORDS",
    "THEN_PHRASES",
    "THIRD_PERSON_VERB",
    "build_lexicon",
    "inflect",
]

# =============================================================================== chunker words
#: number words read as ids and quantities ("cage one", "two ROVs")
NUMBER_WORDS: Mapping[str, int] = MappingProxyType({
    "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6, "seven": 7, "eight": 8,
    "nine": 9, "ten": 10, "eleven": 11, "twelve": 12,
})
#: nouns naming a cage (singular / plural; "ones" only after an adjective: "the other ones")
CAGE_NOUNS_SINGULAR: frozenset[str] = frozenset({"cage", "net", "pen", "enclosure"})
CAGE_NOUNS_PLURAL: frozenset[str] = frozenset({"cages", "nets", "pens", "enclosures", "ones"})
#: nouns naming an ROV (singular / plural)
ROV_NOUNS_SINGULAR: frozenset[str] = frozenset({"rov", "vehicle", "robot", "drone", "unit"})
ROV_NOUNS_PLURAL: frozenset[str] = frozenset({"rovs", "vehicles", "robots", "drones", "units"})
#: words between two ids that make a range ("cages 1-3", "1 to 3", "1 through 3")
RANGE_WORDS: frozenset[str] = frozenset({"-", "to", "through", "thru", "till", "until"})
#: marks between a noun and its id ("rov-1", "cage #1", "cage no. 1")
ID_MARKS: frozenset[str] = frozenset({"-", "#", "no", "number", "nr"})
#: units after a number that make it a quantity, not an id ("cage 1, 50% battery")
QUANTITY_UNITS: frozenset[str] = frozenset({"%", "percent", "per", "pct", "m", "meter",
                                            "meters", "metre", "metres"})
#: pronouns that refer to the ROV(s) named last
PRONOUNS: frozenset[str] = frozenset({"it", "its", "they", "them", "their", "itself"})


# =============================================================================== tagger words
def inflect(*stems: str) -> list[str]:
    """Verb forms: stem, stem+s/es, +ed, +ing (simple English inflection, enough here).

    Parameters
    ----------
    *stems : str
        Bare verbs, e.g. ``"inspect"``.

    Returns
    -------
    list of str
        Four forms per stem, e.g. ``inspect, inspects, inspected, inspecting``.
    """
    out: list[str] = []
    for s in stems:
        out.append(s)
        out.append(s + "es" if s.endswith(("s", "sh", "ch", "x")) else s + "s")
        base = s[:-1] if s.endswith("e") else s
        out.append(base + "ed")
        out.append(base + "ing")
    return out


_PHRASE_LISTS: dict[str, list[str]] = {
    "INSPECT": inflect("inspect", "check", "survey", "examine", "cover", "visit", "handle",
                       "service", "monitor", "assess", "observe")
    + ["scan", "scans", "scanned", "scanning", "inspection", "inspections", "do", "does",
       "did", "doing", "done", "take", "takes", "took", "taking", "taken",
       "look at", "looks at", "take care of", "takes care of", "deal with", "deals with",
       "responsible for", "in charge of", "get", "gets", "is inspected", "are inspected",
       "be inspected", "be checked", "be covered", "be surveyed", "be scanned", "be visited",
       "look over", "looks over", "looking over", "looked over", "go over", "goes over",
       "have a look at", "take a look at", "looked at", "looking at", "be done",
       "go to", "goes to", "go to work on"],
    "ASSIGN": inflect("assign", "allocate", "task", "dispatch", "deploy", "delegate")
    + ["let", "lets", "have", "make", "send", "sends", "sent", "give", "gives", "given"],
    "USE": inflect("use", "utilise", "utilize", "employ") + ["make use of"],
    "WITH": ["with", "by", "via"],
    "FOR": ["for"],
    "TO": ["to"],
    "IDLE": ["idle", "unused", "standby", "on standby", "stand by", "stands by", "docked",
             "parked", "sit out", "sits out", "stay out", "stays out", "do nothing",
             "does nothing", "at rest", "rest", "rests", "stay put", "stays put",
             "stay home", "stays home", "not participate", "out of the mission",
             "excluded", "inactive", "off", "docks right away", "dock right away",
             "docks at once", "dock at once", "docks immediately", "dock immediately",
             "at the dock", "stays home", "stays docked", "stay docked"],
    "BE": ["be", "is", "are", "was", "were", "stay", "stays", "remain", "remains", "keep",
           "keeps", "leave", "leaves", "been", "being", "kept", "left", "go", "goes",
           "going", "used", "has", "had"],
    "DOCK": inflect("dock", "return", "recharge", "park") + [
        "go back", "goes back", "come back", "comes back", "head back", "heads back",
        "charging", "end at", "ends at", "finish at", "finishes at", "surface"],
    "NEG": ["not", "no", "never", "don't", "dont", "doesn't", "doesnt", "mustn't",
            "shouldn't", "shouldnt", "mustnt", "can't", "cannot", "cant", "won't", "wont",
            "shan't", "isn't", "aren't", "wasn't", "didn't", "without", "none", "nor"],
    "SKIP": inflect("skip", "avoid", "exclude", "omit") + [
        "leave out", "leaves out", "stay away from", "stays away from", "keep away from",
        "keep clear of", "steer clear of", "refrain from", "away from", "out of",
        "clear of", "leave aside"],
    "MODAL": ["must", "should", "shall", "will", "has to", "have to", "had to", "need to",
              "needs to", "is to", "are to", "is required to", "are required to",
              "required to", "ought to", "is supposed to", "supposed to", "need", "needs",
              "required", "requires", "require"],
    "PERMIT": ["may", "can", "could", "might", "is allowed to", "are allowed to",
               "allowed to", "is free to", "free to", "is permitted to", "permitted to",
               "allow", "allows", "allowed"],
    "ONLY": ["only", "exclusively", "solely", "just", "exactly", "nothing else",
             "and nothing else", "no other cages"],
    "ALONE": ["alone", "on its own", "by itself"],
    "ORDER": ["sequentially", "in order", "in this order", "in that order",
              "in the given order", "in the order given", "in the listed order",
              "in the order listed", "in the stated order", "in the same order",
              "in sequence", "one after another", "one after the other", "consecutively",
              "successively", "in turn", "first", "firstly", "in that sequence",
              "in this sequence", "in the given sequence", "then", "next", "after that",
              "followed by", "and then"],
    "UNORDERED": ["in any order", "any order", "in whatever order", "in no particular order"],
    "EXCEPT": ["except", "except for", "excluding", "but not", "other than", "apart from",
               "save for", "with the exception of", "aside from", "not including",
               "besides"],
    "IF": ["if", "when", "whenever", "in case", "provided that", "provided",
           "in the event that", "assuming that", "given that", "should it"],
    "UNLESS": ["unless"],
    "DESPITE": ["even though", "even if", "although", "though", "despite", "in spite of",
                "notwithstanding"],
    "BREAK": inflect("ignore", "disregard", "bypass", "override", "violate", "drain",
                     "deplete", "waive", "suspend")
    + ["regardless of", "no matter", "irrespective of", "break", "breaks", "breaking",
       "don't care about", "do not care about", "forget about", "forget", "run out",
       "runs out", "run down", "empty"],
    "RULE": ["rule", "rules", "constraint", "constraints", "limit", "limits",
             "limitation", "limitations", "requirement", "requirements", "restriction",
             "restrictions", "safety", "threshold", "reserve", "check", "checks",
             "the rule", "the rules"],
    "BATTERY": ["battery", "batteries", "charge", "energy", "state of charge", "soc",
                "power", "battery level", "battery levels", "levels", "level",
                "battery budget", "budget", "capacity"],
    "CMP_MAX": ["under", "below", "less than", "lower than", "max", "maximum",
                "limited to", "capped at", "cap of", "cap", "capped", "limit of",
                "not exceeding", "within", "a maximum of", "as capped at"],
    "CMP_LE": ["at most", "no more than", "not more than", "up to", "not above",
               "no higher than", "not higher than", "not over"],
    "CMP_MIN": ["above", "over", "more than", "higher than", "greater than", "minimum",
                "min", "a minimum of"],
    "CMP_GE": ["at least", "no less than", "not less than", "not below", "no lower than"],
    "ASIF": ["as if", "as though", "pretend", "pretending", "pretend that", "assume",
             "assuming", "treat", "treating", "as having", "starting with", "start with",
             "starts with", "start at", "starting at", "starts at", "begins with",
             "begin with"],
    "THRUSTER": ["thruster", "thrusters", "motor", "motors", "propeller", "propellers"],
    "FAILED": ["failed", "faulty", "broken", "damaged", "defective", "dead", "inoperative",
               "malfunctioning", "not working", "out of order", "lost", "failure",
               "failures", "fault", "faults", "disabled", "non-functional", "nonfunctional",
               "fails", "fail", "has failed", "have failed", "malfunction", "loses",
               "lose", "down"],
    "HEALTHY": ["healthy", "functional", "working", "intact", "fully functional",
                "operational", "fine", "all thrusters working", "in good shape", "works",
                "work"],
    "VERTICAL": ["vertical", "heave", "up-down", "upward", "downward"],
    "HORIZONTAL": ["horizontal", "lateral", "vectored"],
    "DEPTH": ["deep", "deeper", "depth", "depths", "deeper than", "shallower than",
              "less deep than", "lower than the surface", "below the surface",
              "under water", "underwater", "max depth", "maximum depth", "depth limit",
              "shallower", "shallow", "go down to", "goes down to", "dive below",
              "dives below", "dive deeper than", "dive", "dives", "go below", "goes below"],
    "DISTANCE": ["distance", "standoff", "stand-off", "away", "from", "closer", "close",
                 "further", "farther", "nearer", "offset"],
    "METHOD": ["method", "methods", "mode", "technique", "fast", "quick", "thorough",
               "detailed", "high-resolution", "sonar", "camera", "lidar"],
    "DIRECTION": ["direction", "directions", "top", "bottom", "upwards", "downwards",
                  "clockwise", "counterclockwise", "anticlockwise", "top-to-bottom",
                  "bottom-to-top"],
    "CONJ": ["and", "but", "while", "whereas", "so", "and also", "but also", "so that",
             "also", "as well as", "plus", "or"],
    "FILLER": [
        "please", "kindly", "could you", "can you", "would you", "will you", "i want",
        "i'd like", "i would like", "we want", "we need", "i need", "i want you to",
        "we would like", "i'd like you to", "let's", "lets", "the", "a", "an", "of", "all",
        "each", "every", "both", "plan", "plans", "planning", "planned", "mission",
        "missions", "efficient", "efficiently", "optimal", "optimally", "optimised",
        "optimized", "optimise", "optimize", "shortest", "quickly", "safe", "safely",
        "ok", "okay", "hi", "hello", "hey", "thanks", "thank you", "now", "today",
        "make sure", "ensure", "ensuring", "that", "be sure", "go ahead", "start",
        "perform", "carry out", "execute", "run", "conduct", "complete", "finish",
        "routine", "full", "entire", "whole", "job", "work", "tasks", "route", "routes",
        "path", "paths", "tour", "at the end", "in the end", "finally", "when done",
        "when finished", "afterwards", "afterward", "after", "as well", "too",
        "as needed", "if needed", "when needed", "where needed", "if necessary",
        "when necessary", "as necessary", "where necessary", "if required",
        "when required", "as required", "intermediate", "in between", "between",
        "along the way", "on the way", "midway", "in the middle", "operation",
        "fish farm", "farm", "aquaculture", "site", "one", "available", "given",
        "current", "currently", "accordingly", "assign accordingly", "plan accordingly",
        "adjust accordingly", "adjust", "at", "in", "on", "into", "this", "these", "those",
        "again", "standard", "the standard method", "standard method", "using the",
        "each one", "each of them", "respective", "their own", "own", "there", "here",
        "stations", "docking", "a docking", "recharging", "charged", "level", "percent",
        "possible", "as possible", "as fast as possible", "as soon as possible",
        "you", "i", "we", "me", "us", "our", "my", "then", "so", "is", "are", "be",
        "assigned", "aquachat", "fishnets", "fishnet", "which", "who", "what",
        "do the", "instead", "meanwhile", "simultaneously", "in parallel", "together",
        "jointly", "between them", "team", "fleet", "whatever", "any",
        "appropriately", "sensibly", "properly", "carefully", "thoroughly",
        # hedges and politeness (never change what is asked)
        "if possible", "where possible", "when possible", "whenever possible",
        "if you can", "whenever necessary", "whenever needed", "whenever required",
        "would you mind", "do you mind", "would you please", "could you please",
        "i'd appreciate it if you could", "thank you very much", "many thanks", "cheers",
        "there", "because", "since",
    ],
    # a share of the work the intent cannot state (refused with the reason)
    "WORKLOAD": ["most", "most of", "the most", "majority", "the majority of", "bulk",
                 "the bulk of", "evenly", "equally", "fairly", "even split", "balance",
                 "balanced", "share", "shares", "sharing", "split", "splits", "divide",
                 "divides", "spread", "half", "half of", "more than half", "less", "fewer",
                 "more work", "less work"],
    # a quantity of cages that does not say which (refused)
    "VAGUE": ["some", "some of", "a few", "few", "several", "a couple of", "couple",
              "certain", "a number of", "a handful of", "various"],
}

#: every role's words and fixed phrases (multi-word phrases are space-separated)
ROLE_PHRASES: Mapping[str, tuple[str, ...]] = MappingProxyType(
    {role: tuple(phrases) for role, phrases in _PHRASE_LISTS.items()})

#: which role a phrase listed under several roles gets: the earliest here (most specific first)
ROLE_PRECEDENCE: tuple[str, ...] = (
    "BREAK", "DESPITE", "IF", "UNLESS", "EXCEPT", "UNORDERED", "ORDER", "CMP_LE", "CMP_GE",
    "CMP_MAX", "CMP_MIN", "ASIF", "WORKLOAD", "VAGUE", "SKIP", "IDLE", "DOCK", "INSPECT",
    "ASSIGN", "USE", "MODAL",
    "PERMIT", "NEG", "ONLY", "ALONE", "THRUSTER", "FAILED", "HEALTHY", "VERTICAL", "HORIZONTAL",
    "DEPTH", "DISTANCE", "METHOD", "DIRECTION", "BATTERY", "RULE", "WITH", "FOR", "TO", "BE",
    "CONJ", "FILLER",
)


def build_lexicon(
    role_phrases: Mapping[str, Sequence[str]] = ROLE_PHRASES,
    precedence: Sequence[str] = ROLE_PRECEDENCE,
) -> dict[tuple[str, ...], str]:
    """The phrase table: word tuple -> role.

    Parameters
    ----------
    role_phrases : mapping of str to sequence of str
        Phrases per role (default :data:`ROLE_PHRASES`).
    precedence : sequence of str
        Roles in the order they claim phrases; a later role does not overwrite an earlier one.

    Returns
    -------
    dict of tuple of str to str
        E.g. ``("look", "at") -> "INSPECT"``; keys in insertion order (role by role).
    """
    out: dict[tuple[str, ...], str] = {}
    for role in precedence:
        for phrase in role_phrases[role]:
            key = tuple(phrase.split())
            out.setdefault(key, role)
    return out


#: the phrase table the tagger reads (word tuple -> role)
LEXICON: Mapping[tuple[str, ...], str] = MappingProxyType(build_lexicon())
#: the most words in one fixed phrase (the tagger's longest match)
LONGEST_PHRASE_WORDS: int = max(len(k) for k in LEXICON)
#: phrases that split clauses (besides "," ":" "(" ")" "-"); tagged CONJ, or THEN below
CLAUSE_SPLIT_PHRASES: frozenset[tuple[str, ...]] = frozenset({
    ("and",), ("but",), ("while",), ("whereas",), ("so",), ("and", "also"), ("but", "also"),
    ("so", "that"), ("then",), ("and", "then"), ("after", "that"), ("plus",),
    ("as", "well", "as"),
})
#: clause splitters that also order the clauses they join (tagged THEN)
THEN_PHRASES: frozenset[tuple[str, ...]] = frozenset({("then",), ("and", "then"),
                                                      ("after", "that")})
#: ORDER phrases that order a list ("then", "first"); every other ORDER phrase is an adverb
#: ("sequentially", "in this order") that may distribute over a sentence's assignments
SEQUENCE_ORDER_WORDS: frozenset[str] = frozenset({"then", "first", "firstly", "next",
                                                  "after that", "followed by", "and then"})
#: a 3rd-person verb form ("docks", "inspects"): a clause starting with one continues its subject
THIRD_PERSON_VERB: re.Pattern[str] = re.compile(r"^[a-z]+s$")
#: rule-breaking verbs that, applied to cages or ROVs only, just mean "leave out"
IGNORE_VERBS: frozenset[str] = frozenset({"ignore", "ignores", "ignored", "ignoring", "disregard",
                                          "disregards", "disregarded", "disregarding", "forget"})
