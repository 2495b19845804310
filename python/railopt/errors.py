"""The exceptions railopt raises. Every error about the input names the field it concerns.

- :class:`StudyError` (a ``ValueError``): a malformed or invalid study, design point, argument
  or state; ``path`` is the field path of the first error (``"design_variables[2].lower"``,
  ``"scenario"``, ``"weights"``), ``errors`` every ``(path, message)`` pair.
- :class:`SimulationError` (a ``RuntimeError``): a run or its post-processing could not be made
  (a derailment is not an error: it is a result, ``derailed`` with f = +inf).
- :class:`GlodsError` (a ``ValueError``): a value told for an unknown or already told
  evaluation, a budget below what is spent, a state that cannot be read.
"""

from __future__ import annotations

from typing import List, Sequence, Tuple


class RailoptError(Exception):
    """Base class of railopt's exceptions."""


class StudyError(RailoptError, ValueError):
    """An invalid study or argument; ``path`` names the field, ``errors`` lists them all."""

    def __init__(self, errors: Sequence[Tuple[str, str]]):
        self.errors: List[Tuple[str, str]] = [(str(p), str(m)) for p, m in errors] or [("", "invalid")]
        self.path: str = self.errors[0][0]
        self.message: str = self.errors[0][1]
        text = "; ".join(f"{p}: {m}" if p else m for p, m in self.errors)
        super().__init__(text)

    def __reduce__(self):  # picklable, so it crosses Ray task boundaries intact
        return (StudyError, (self.errors,))


class SimulationError(RailoptError, RuntimeError):
    """A run or its post-processing that could not be made."""


class GlodsError(RailoptError, ValueError):
    """A GLODS ask/tell call that the optimiser refuses."""
