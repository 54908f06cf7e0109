"""Discretized progress (DGB): goals drawn from the cells of the goal space with the most progress.

Explauto 1.4's ``DiscretizedProgress``, rule for rule (``docs/exploration.md``); the config is
:class:`DiscretizedProgressConfig`.
"""

from __future__ import annotations

import bisect
import math
from collections import deque
from dataclasses import dataclass
from typing import Literal

import numpy as np

from selftouch.validation import (
    Interval,
    Options,
    ParameterError,
    Sequence_,
    param,
    validate_fields,
)

from .interest import InterestModel

__all__ = ["DiscretizedProgressConfig", "DiscretizedProgress"]


@dataclass(frozen=True, kw_only=True)
class DiscretizedProgressConfig:
    """Discretized progress (DGB), Explauto 1.4 rules."""

    kind: Literal["discretized_progress"] = param(
        "discretized_progress", constraint=Options(("discretized_progress",)), doc="model tag"
    )
    """Tag naming the interest model (used to read configs back from plain data)."""

    cells: tuple[int, ...] = param(
        (15, 15),
        constraint=Sequence_(Interval(int, 1, 4096), min_len=1, max_len=8),
        doc="cells per axis",
    )
    """Number of cells along each observation axis (``(m, n)`` for a 2-D goal space)."""

    window: int = param(10, constraint=Interval(int, 2, 1000), doc="FIFO length")
    """Length of each cell's competence FIFO (Explauto ``win_size``: 10). Interest compares the
    means of its older ``window // 2`` and newer ``window - window // 2`` entries."""

    eps: float = param(0.1, constraint=Interval(float, 0.0, 1.0), doc="random-cell probability")
    """Probability of a uniformly random cell instead of one drawn by interest (scripts: 0.1,
    Explauto default 0.3)."""

    novelty: Literal["explauto", "first_reach"] = param(
        "explauto", constraint=Options(("explauto", "first_reach")), doc="novelty rule"
    )
    """When the reached cell gets a novelty entry 1.0. ``"explauto"`` (the code): when its FIFO sums
    to zero after the competence update. ``"first_reach"``: the first time the cell is reached."""

    def __post_init__(self) -> None:
        validate_fields(self)


class DiscretizedProgress(InterestModel):
    """Discretized progress (DGB): Explauto 1.4 ``DiscretizedProgress`` rule for rule.

    The goal space ``[low, high]`` is split into ``cells[0] x cells[1] x ...`` cells. Cell edges and
    the cell of a point are Explauto's (``numpy.digitize`` on the inner edges), so points outside
    the bounds fall in the border cells; the flat cell index is row-major (C order) over the axes.
    Each cell keeps a FIFO of its last ``window`` entries, initialised with zeros.

    On ``update(g, x)`` (a touch):

    1. competence ``c = (dmax - clip(|g - x|, dmax/10, dmax)) / (dmax - dmax/10)``, ``dmax`` the
       cell diagonal, is appended to the FIFO of g's cell **only if x falls in g's cell**;
    2. novelty: then, if x's cell FIFO sums to zero (rule ``"explauto"``; or, with rule
       ``"first_reach"``, if x's cell was never reached before), 1.0 is appended to it;
    3. the cell's progress is ``mean(older half) - mean(newer half)`` of its FIFO (positive when the
       competence dropped); its interest is the absolute value.

    The two novelty rules differ in one case only: the first time a cell is reached *by a goal in
    that same cell*, Explauto appends the competence first, the FIFO no longer sums to zero and no
    novelty entry follows; ``"first_reach"`` appends both. (Under ``"explauto"`` a cell whose FIFO
    has been flushed back to all zeros would also count as novel again; competences of same-cell
    reaches are > 0 except at exactly the cell diagonal, so this practically never happens.)

    ``ask()``: with probability ``eps`` a uniformly random cell; otherwise a cell drawn with
    probability proportional to its interest (uniform when every interest is zero, as Explauto's
    ``discrete_random_draw``); the goal is uniform inside the cell. Random draws in this order: one
    uniform for the eps test, one for the cell, ``obs_dim`` for the goal.

    Args:
        low: ``(obs_dim,)`` lower goal bound in m.
        high: ``(obs_dim,)`` upper goal bound in m.
        config: grid, window, eps, novelty rule.
        rng: random generator.
    """

    def __init__(
        self,
        low: np.ndarray,
        high: np.ndarray,
        *,
        config: DiscretizedProgressConfig | None = None,
        rng: np.random.Generator,
    ) -> None:
        super().__init__(low, high, rng=rng)
        self.config = config if config is not None else DiscretizedProgressConfig()
        cells = tuple(self.config.cells)
        if len(cells) != self.dim:
            raise ParameterError(
                f"The 'cells' parameter of DiscretizedProgressConfig must have one entry per "
                f"goal-space axis ({self.dim}). Got {cells!r} instead."
            )
        self.cells = cells
        self.n_cells = int(np.prod(cells))
        widths = (self.high - self.low) / np.array(cells, dtype=np.float64)
        # Explauto Space: inner edges linspace(min + w, max - w, card - 1)
        self._inner = [
            np.linspace(self.low[d] + widths[d], self.high[d] - widths[d], cells[d] - 1).tolist()
            for d in range(self.dim)
        ]
        self._edges = [
            np.array([self.low[d], *self._inner[d], self.high[d]]) for d in range(self.dim)
        ]
        self._strides = [int(np.prod(cells[d + 1 :])) for d in range(self.dim)]
        multi = np.unravel_index(np.arange(int(np.prod(cells))), cells)
        self._cell_low = np.stack([self._edges[d][multi[d]] for d in range(self.dim)], axis=1)
        self._cell_width = (
            np.stack([self._edges[d][multi[d] + 1] for d in range(self.dim)], axis=1)
            - self._cell_low
        )
        self.dist_max = float(np.sqrt(np.sum(widths**2)))
        self.dist_min = self.dist_max / 10.0
        self.window = int(self.config.window)
        self._half = self.window // 2
        self._queues = [deque([0.0] * self.window, maxlen=self.window) for _ in range(self.n_cells)]
        self._progress = np.zeros(self.n_cells)
        self._interest = np.zeros(self.n_cells)
        self._reached = np.zeros(self.n_cells, dtype=bool)
        self._cumsum: np.ndarray | None = None
        self._eps = float(self.config.eps)
        self._explauto_novelty = self.config.novelty == "explauto"

    # -- geometry
    def cell_of(self, point: np.ndarray) -> int:
        """Flat index of the cell holding ``point (obs_dim,)`` (border cells for outside points)."""
        index = 0
        for d in range(self.dim):
            index += bisect.bisect_right(self._inner[d], float(point[d])) * self._strides[d]
        return index

    def cell_bounds(self, index: int) -> tuple[np.ndarray, np.ndarray]:
        """``(low, high)`` corners ``(obs_dim,)`` of cell ``index``."""
        lo = self._cell_low[int(index)].copy()
        return lo, lo + self._cell_width[int(index)]

    def competence(self, goal: np.ndarray, outcome: np.ndarray) -> float:
        """Normalised competence in [0, 1] of reaching ``outcome`` for ``goal``."""
        d = math.dist(goal, outcome)
        d = min(max(d, self.dist_min), self.dist_max)
        return (self.dist_max - d) / (self.dist_max - self.dist_min)

    # -- learning rule
    def _push(self, index: int, value: float) -> None:
        queue = self._queues[index]
        queue.append(value)
        values = list(queue)
        half = self._half
        progress = sum(values[:half]) / half - sum(values[half:]) / (self.window - half)
        self._progress[index] = progress
        self._interest[index] = abs(progress)
        self._cumsum = None

    def update(self, proposal: np.ndarray, outcome: np.ndarray) -> None:
        """Apply the competence, gating and novelty rules: goal ``proposal`` reached ``outcome``."""
        goal_cell = self.cell_of(proposal)
        reached_cell = self.cell_of(outcome)
        if goal_cell == reached_cell:
            self._push(goal_cell, self.competence(proposal, outcome))
        if self._explauto_novelty:
            if sum(self._queues[reached_cell]) == 0.0:
                self._push(reached_cell, 1.0)
        elif not self._reached[reached_cell]:
            self._push(reached_cell, 1.0)
        self._reached[reached_cell] = True

    # -- sampling
    def sample_cell(self) -> int:
        """Draw a cell index: eps-random, else proportional to interest (uniform if all zero)."""
        rng = self.rng
        if rng.random() < self._eps:
            return int(rng.integers(self.n_cells))
        if self._cumsum is None:
            self._cumsum = np.cumsum(self._interest)
        total = float(self._cumsum[-1])
        if not total > 0.0:
            return int(rng.integers(self.n_cells))
        index = int(np.searchsorted(self._cumsum, rng.random() * total, side="right"))
        if index >= self.n_cells:  # rounding at the very top: the last cell with interest
            index = int(np.flatnonzero(self._interest > 0)[-1])
        return index

    def _propose(self) -> np.ndarray:
        index = self.sample_cell()
        goal = self.rng.random(self.dim)
        goal *= self._cell_width[index]
        goal += self._cell_low[index]  # low + u * width, in place
        return goal

    # -- inspection
    @property
    def queues(self) -> np.ndarray:
        """``(n_cells, window)`` FIFO contents, oldest entry first."""
        return np.array([list(q) for q in self._queues])

    @property
    def progress(self) -> np.ndarray:
        """``(n_cells,)`` signed progress ``mean(older half) - mean(newer half)``."""
        return self._progress.copy()

    @property
    def interest(self) -> np.ndarray:
        """``(n_cells,)`` interest ``|progress|``."""
        return self._interest.copy()

    def probabilities(self) -> np.ndarray:
        """``(n_cells,)`` probability of each cell being drawn by :meth:`sample_cell`."""
        total = self._interest.sum()
        base = self._interest / total if total > 0 else np.full(self.n_cells, 1.0 / self.n_cells)
        return self._eps / self.n_cells + (1.0 - self._eps) * base

    def interest_map(self) -> np.ndarray:
        """``(cells[0], cells[1], ...)`` interest; ``[i, j]`` is cell i along axis 0, j along 1."""
        return self._interest.reshape(self.cells).copy()
