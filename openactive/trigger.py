"""Triggers: when a writer or checkpoint fires (the idea of ``hoomd/trigger.py``).

A trigger is called with a step number and answers whether its operation is due at that step.
``Simulation`` steps in chunks that end on every step any trigger can fire at
(:meth:`Trigger.next_after`), so triggers never miss a step.
"""

from __future__ import annotations

from dataclasses import dataclass


class Trigger:
    """Base class: ``trigger(step) -> bool`` and the next step after ``step`` it fires at."""

    def __call__(self, step: int) -> bool:  # pragma: no cover - abstract
        raise NotImplementedError

    def next_after(self, step: int) -> int | None:  # pragma: no cover - abstract
        """The smallest step > ``step`` at which the trigger fires (None: never again)."""
        raise NotImplementedError


@dataclass(frozen=True)
class Periodic(Trigger):
    """Fires every ``period`` steps, at steps ``phase + m * period``."""

    period: int
    phase: int = 0

    def __post_init__(self) -> None:
        if isinstance(self.period, bool) or not isinstance(self.period, int) or self.period < 1:
            raise ValueError(f"Periodic: period must be an integer >= 1, got {self.period!r}")
        if not isinstance(self.phase, int) or not 0 <= self.phase < self.period:
            raise ValueError(f"Periodic: phase must be an integer in [0, period), "
                             f"got {self.phase!r}")

    def __call__(self, step: int) -> bool:
        return (step - self.phase) % self.period == 0

    def next_after(self, step: int) -> int:
        return step + self.period - (step - self.phase) % self.period
