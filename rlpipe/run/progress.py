"""A training loop's counters, in one typed place: the loop owns and advances them, the
collectors read where a resumed run starts, the bookkeeping logs them, and every checkpoint
holds them under "progress" (``state_dict``; a resume loads them back and counts itself)."""

from __future__ import annotations

import dataclasses


@dataclasses.dataclass
class Progress:
    frames: int = 0
    """Frames collected so far (a resumed run continues the count)."""
    episodes: int = 0
    """Training episodes finished."""
    updates: int = 0
    """Gradient steps applied (skipped non-finite batches not counted)."""
    debt: float = 0.0
    """DQN: the fraction of an update owed (algo.updates_per_batch below 1 accumulates)."""
    resumes: int = 0
    """Times the run was resumed from a checkpoint."""

    def state_dict(self) -> dict:
        return dataclasses.asdict(self)

    def resume_from(self, saved: dict) -> None:
        """The counters of a checkpoint (one written before a counter existed leaves it at
        its default), one more resume counted."""
        for field in dataclasses.fields(self):
            if field.name in saved:
                setattr(self, field.name, type(getattr(self, field.name))(saved[field.name]))
        self.resumes += 1
