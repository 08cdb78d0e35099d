"""Error types of hislo.

Every error a user can cause (bad input file, value out of range, unsafe loading plan)
is a :class:`HisloError`: the CLI prints its message and exits with status 2, without a
traceback. A message names the field, the value and what is allowed.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class HisloError(Exception):
    """Base class of every error hislo raises on purpose."""


class InputError(HisloError, ValueError):
    """A value given by the user is invalid.

    Parameters
    ----------
    field : str
        Dotted path of the field (``plan.dump_height_m``) or column name.
    value : object
        The offending value, as given.
    allowed : str
        What would have been accepted (a range with its unit, a list of names ...).
    hint : str, optional
        What to change.
    """

    def __init__(self, field: str, value: object, allowed: str, hint: str | None = None):
        self.field = field
        self.value = value
        self.allowed = allowed
        self.hint = hint
        msg = f"{field} = {value!r} is not valid: allowed {allowed}"
        if hint:
            msg += f". {hint}"
        super().__init__(msg)


class ScenarioError(HisloError, ValueError):
    """A scenario (file or object) is invalid; the message lists every problem found."""

    def __init__(self, problems: list[str], source: str | None = None):
        self.problems = list(problems)
        head = f"invalid scenario{f' in {source}' if source else ''}"
        super().__init__(head + ":\n  - " + "\n  - ".join(self.problems))


class UnitError(InputError):
    """A quantity was given in a unit hislo does not know or of the wrong dimension."""


class ClearanceError(HisloError, ValueError):
    """The loading plan puts the opening dipper door closer to the truck than is safe."""


class SimulationError(HisloError, RuntimeError):
    """A simulation stopped because its state became unphysical (NaN, runaway, overlap)."""


class DataFileError(HisloError, ValueError):
    """A data or record file is unreadable or malformed; the message names row/column."""


def close_matches(word: str, choices: Iterable[str], n: int = 3) -> list[str]:
    """Return up to ``n`` entries of ``choices`` that look like ``word`` (typo hints)."""
    return difflib.get_close_matches(word, list(choices), n=n, cutoff=0.6)


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """A ``did you mean ...?`` suffix, or a list of the valid names if nothing is close."""
    choices = sorted(choices)
    hits = close_matches(word, choices)
    if hits:
        return "did you mean " + " or ".join(repr(h) for h in hits) + "?"
    return "valid names: " + ", ".join(choices)
