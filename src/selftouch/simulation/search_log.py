"""The bookkeeping of a movement search (``reachability.movement_search``): what it touched, and
the commands of each block."""

from __future__ import annotations

import numpy as np

from selftouch.interface import ActionSpace
from selftouch.simulation.task import SelfTouchTask

__all__ = ["SearchLog", "block_commands"]


class SearchLog:
    """A search's record: touches per taxel, each taxel's first block, the touching commands."""

    def __init__(self, view: SelfTouchTask, n_taxels: int, block: int) -> None:
        self.view, self.block, self.done = view, block, 0
        self.counts, self.first = np.zeros(n_taxels, dtype=int), np.full(n_taxels, -1, dtype=int)
        self.touching: list[np.ndarray] = []
        self.touched: list[int] = []

    def run(self, q: np.ndarray) -> None:
        """Execute one movement and record its touch."""
        touch = self.view.execute(q)
        if touch is not None:
            self.counts[touch.taxel] += 1
            self.touching.append(q)
            self.touched.append(touch.taxel)
            if self.first[touch.taxel] < 0:
                self.first[touch.taxel] = self.done // self.block
        self.done += 1


def block_commands(
    rng: np.random.Generator,
    space: ActionSpace,
    n: int,
    spread: float,
    step: float,
    touching: list[np.ndarray],
) -> np.ndarray:
    """``n`` commands: uniform, near home, and steps from touching commands (a third each)."""
    third = n // 3
    qs = [
        rng.uniform(space.low, space.high, size=(n - 2 * third, space.motor_dim)),
        np.clip(
            space.home + rng.uniform(-spread, spread, size=(third, space.motor_dim)),
            space.low,
            space.high,
        ),
    ]
    if touching:
        seeds = np.array(touching)[rng.integers(0, len(touching), size=third)]
        steps = rng.normal(0.0, step, size=seeds.shape)
        qs.append(np.clip(seeds + steps, space.low, space.high))
    else:
        qs.append(rng.uniform(space.low, space.high, size=(third, space.motor_dim)))
    return np.vstack(qs)
