"""SAGG-RIAC (Baranes & Oudeyer 2013): goals drawn from a tree of regions split by progress.

The interest tree's rules and their deviations from Explauto are described in
``docs/exploration.md``; the config is :class:`SaggRiacConfig`.
"""

from __future__ import annotations

import bisect
import itertools
import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from selftouch.validation import Interval, Options, ParameterError, param, validate_fields

from .interest import InterestModel

__all__ = ["SaggRiacConfig", "SaggRiac"]


@dataclass(frozen=True, kw_only=True)
class SaggRiacConfig:
    """SAGG-RIAC interest tree (Explauto ``tree`` model, softmax sampling over leaves)."""

    kind: Literal["sagg_riac"] = param("sagg_riac", constraint=Options(("sagg_riac",)), doc="tag")
    """Tag naming the interest model (used to read configs back from plain data)."""

    max_points_per_region: int = param(20, constraint=Interval(int, 2, None), doc="split threshold")
    """A region holding this many goals splits when the next goal arrives (scripts: 20 low-res,
    10 high-res)."""

    window: int = param(10, constraint=Interval(int, 2, None), doc="progress window")
    """Number of a region's latest goals whose competences define its progress (scripts: 10). Must
    be smaller than ``max_points_per_region`` (as in Explauto)."""

    max_depth: int = param(20, constraint=Interval(int, 0, 64), doc="maximum tree depth")
    """Regions at this depth never split."""

    split_mode: Literal["best_interest_diff", "median", "middle"] = param(
        "best_interest_diff",
        constraint=Options(("best_interest_diff", "median", "middle")),
        doc="split rule",
    )
    """Where a region splits (on its dimensions in turn): ``"best_interest_diff"`` maximises
    ``n_lower * n_greater * |progress_lower - progress_greater|`` over candidate cuts (Baranes and
    Oudeyer 2013; Explauto default); ``"median"`` of the goals; ``"middle"`` of the region."""

    temperature: float = param(
        0.2, constraint=Interval(float, 0.0, None, closed="neither"), doc="softmax temperature"
    )
    """Leaf probabilities are ``exp(p / (p_max * temperature))`` (Explauto default 0.2)."""

    volume_weighting: bool = param(True, constraint=Options((True, False)), doc="weight by volume")
    """Whether a leaf's progress is multiplied by its volume before the softmax (Explauto: True)."""

    competence_power: float = param(
        1.0, constraint=Interval(float, 0.0, None, closed="neither"), doc="competence exponent"
    )
    """Competence of goal g reached at x is ``exp(-competence_power * |g - x|)`` (|g - x| in m;
    Explauto's default ``competence_exp`` has power 1)."""

    def __post_init__(self) -> None:
        validate_fields(self)
        if self.window >= self.max_points_per_region:
            raise ParameterError(
                f"The 'window' parameter of SaggRiacConfig must be smaller than "
                f"max_points_per_region={self.max_points_per_region}. Got {self.window!r} instead."
            )


def _latest_progress(competences: list[float], window: int) -> float:
    """``|mean(newer half) - mean(older half)|`` of the latest ``window`` of ``competences``."""
    if len(competences) <= 1:
        return 0.0
    values = competences[-window:]
    n = len(values)
    half = n // 2
    return abs(sum(values[half:]) / (n - half) - sum(values[:half]) / half)


def _window_progress(idxs: list[int], competences: list[float], window: int) -> float:
    """:func:`_latest_progress` of the goals ``idxs`` (in insertion, i.e. increasing, order)."""
    if len(idxs) <= 1:
        return 0.0
    return _latest_progress([competences[i] for i in idxs[-window:]], window)


class _Region:
    """A node of the SAGG-RIAC tree: a box of the goal space and the goals that fell in it.

    Its progress is computed when read, once per change of ``idxs`` (which sets ``_progress`` to
    ``None``).
    """

    __slots__ = (
        "low",
        "high",
        "width",
        "idxs",
        "split_dim",
        "split_value",
        "lower",
        "greater",
        "depth_left",
        "volume",
        "position",
        "_competences",
        "_window",
        "_progress",
    )

    def __init__(
        self,
        low: np.ndarray,
        high: np.ndarray,
        idxs: list[int],
        split_dim: int,
        depth_left: int,
        competences: list[float],
        window: int,
    ) -> None:
        self.low = low
        self.high = high
        self.width = high - low
        self.idxs = idxs
        self.split_dim = split_dim
        self.split_value = 0.0
        self.lower: _Region | None = None
        self.greater: _Region | None = None
        self.depth_left = depth_left
        self.volume = float(np.prod(self.width))
        self.position = 0  # index among the leaves, while a leaf
        self._competences = competences  # the model's list, shared
        self._window = window
        self._progress: float | None = None

    @property
    def is_leaf(self) -> bool:
        return self.lower is None

    @property
    def progress(self) -> float:
        """``|mean(newer half) - mean(older half)|`` of the latest ``window`` competences."""
        if self._progress is None:
            self._progress = _window_progress(self.idxs, self._competences, self._window)
        return self._progress


class SaggRiac(InterestModel):
    """SAGG-RIAC: an adaptive partition of the goal space by competence progress.

    Each told goal (with a touch) is stored with its competence ``exp(-power * |g - x|)`` and filed
    in the leaf region holding it. A leaf already holding ``max_points_per_region`` goals splits
    (when the next goal arrives, on its dimensions in turn, by ``split_mode``) unless it is at
    ``max_depth``. A region's progress is ``|mean(newer half) - mean(older half)|`` of the
    competences of its latest ``window`` goals (Explauto ``abs_deriv_smooth``).

    ``ask()``: with one region, a uniform goal. Otherwise a leaf is drawn with probability
    ``exp(p / (p_max * temperature))`` (``p`` = progress, times volume if ``volume_weighting``) and
    the goal is uniform inside it. When every leaf has zero progress (``p_max = 0``) this one draw
    is a uniform goal over the whole space. Explauto's version fell back to an epsilon-greedy draw
    that overwrote the shared ``sampling_mode`` dict, so one fallback switched the tree to greedy or
    random sampling for the rest of the run; here the fallback changes no state.

    Args:
        low: ``(obs_dim,)`` lower goal bound in m.
        high: ``(obs_dim,)`` upper goal bound in m.
        config: tree parameters.
        rng: random generator (sampling and random split candidates).
    """

    def __init__(
        self,
        low: np.ndarray,
        high: np.ndarray,
        *,
        config: SaggRiacConfig | None = None,
        rng: np.random.Generator,
    ) -> None:
        super().__init__(low, high, rng=rng)
        self.config = config if config is not None else SaggRiacConfig()
        self._goals: list[list[float]] = []
        self._competences: list[float] = []
        self._width = self.high - self.low
        self.root = self._region(self.low.copy(), self.high.copy(), [], 0, self.config.max_depth)
        self._leaves: list[_Region] | None = [self.root]
        # sampling cache: per-leaf softmax inputs, leaves whose input changed, softmax and cumsum
        self._weights: np.ndarray | None = None
        self._stale: list[_Region] = []
        self._softmax: tuple[np.ndarray, list[float]] | None = None
        self._softmax_valid = False

    def _region(
        self, low: np.ndarray, high: np.ndarray, idxs: list[int], split_dim: int, depth: int
    ) -> _Region:
        return _Region(low, high, idxs, split_dim, depth, self._competences, self.config.window)

    # -- progress and splitting
    def _split(self, node: _Region) -> None:
        d = node.split_dim
        values = np.array([self._goals[i][d] for i in node.idxs])
        mode = self.config.split_mode
        if mode == "median":
            split = float(np.median(values))
        elif mode == "middle":
            split = float((node.low[d] + node.high[d]) / 2.0)
        else:  # best_interest_diff (Explauto): best of candidate cuts
            ordered = np.sort(values)
            if len(values) > self.config.max_points_per_region:
                lo, hi = ordered[0], ordered[-1]
                candidates = lo + self.rng.random(self.config.max_points_per_region) * (hi - lo)
            else:
                candidates = (ordered[:-1] + ordered[1:]) / 2.0
            # each goal's coordinate and competence, in insertion order
            pairs = list(
                zip(values.tolist(), [self._competences[i] for i in node.idxs], strict=True)
            )
            window = self.config.window
            fitness = np.empty(len(candidates))
            for c, cut in enumerate(candidates.tolist()):
                low = [comp for v, comp in pairs if v <= cut]
                high = [comp for v, comp in pairs if v > cut]
                fitness[c] = (
                    len(low)
                    * len(high)
                    * abs(_latest_progress(low, window) - _latest_progress(high, window))
                )
            split = float(candidates[int(np.argmax(fitness))])
        idxs_arr = np.array(node.idxs)
        low_idx = idxs_arr[values <= split].tolist()
        high_idx = idxs_arr[values > split].tolist()
        next_dim = (d + 1) % self.dim
        l_high = node.high.copy()
        l_high[d] = split
        g_low = node.low.copy()
        g_low[d] = split
        node.split_value = split
        node.lower = self._region(node.low.copy(), l_high, low_idx, next_dim, node.depth_left - 1)
        node.greater = self._region(
            g_low, node.high.copy(), high_idx, next_dim, node.depth_left - 1
        )
        for child in (node.lower, node.greater):
            if len(child.idxs) > self.config.max_points_per_region and child.depth_left > 0:
                self._split(child)
        self._leaves = None

    def update(self, proposal: np.ndarray, outcome: np.ndarray) -> None:
        """Store goal ``proposal`` with its competence and file it in the tree (maybe splitting)."""
        goal = np.asarray(proposal, dtype=np.float64)
        coords = goal.tolist()
        if len(coords) < 8:  # NumPy sums fewer than 8 terms in order, as here
            d2 = 0.0
            for a, b in zip(coords, np.asarray(outcome).tolist(), strict=True):
                t = a - b
                d2 += t * t
            distance = math.sqrt(d2)
        else:
            distance = float(np.sqrt(np.sum((goal - np.asarray(outcome)) ** 2)))
        idx = len(self._goals)
        self._goals.append(coords)
        self._competences.append(float(np.exp(-self.config.competence_power * distance)))
        full = self.config.max_points_per_region
        node = self.root
        while True:
            if node.lower is None and len(node.idxs) >= full and node.depth_left > 0:
                self._split(node)
            node.idxs.append(idx)
            node._progress = None  # to be computed again
            if node.lower is None:
                break
            assert node.greater is not None
            node = node.greater if coords[node.split_dim] >= node.split_value else node.lower
        self._stale.append(node)

    # -- sampling
    def leaves(self) -> list[_Region]:
        """The current leaf regions (left to right)."""
        if self._leaves is None:
            out: list[_Region] = []
            stack = [self.root]
            while stack:
                node = stack.pop()
                if node.is_leaf:
                    node.position = len(out)
                    out.append(node)
                else:
                    assert node.lower is not None and node.greater is not None
                    stack.append(node.greater)
                    stack.append(node.lower)
            self._leaves = out
            self._weights = None
        return self._leaves

    def _sampling(self) -> tuple[np.ndarray, list[float]] | None:
        """``(probabilities, cumulative sums)`` of the leaves, or ``None`` for a uniform draw.

        Cached; after a tell only the told leaf's softmax input is recomputed (the same product
        as from scratch, so the same numbers). The cumulative sums are NumPy's ``cumsum`` (a
        running sum, in order) as floats.
        """
        leaves = self.leaves()
        weighted = self.config.volume_weighting
        if self._weights is None:
            p = np.array([leaf.progress for leaf in leaves])
            if weighted:
                p = p * np.array([leaf.volume for leaf in leaves])
            self._weights = p
            self._stale.clear()
            self._softmax_valid = False
        elif self._stale:
            p = self._weights
            for leaf in self._stale:
                p[leaf.position] = leaf.progress * leaf.volume if weighted else leaf.progress
            self._stale.clear()
            self._softmax_valid = False
        if not self._softmax_valid:
            self._softmax = None
            p = self._weights
            p_max = float(p.max())
            if len(leaves) > 1 and math.isfinite(p_max) and p_max > 0.0:
                w = np.exp(p / (p_max * self.config.temperature))
                probabilities = w / w.sum()
                self._softmax = probabilities, list(itertools.accumulate(probabilities.tolist()))
            self._softmax_valid = True
        return self._softmax

    def leaf_probabilities(self) -> np.ndarray | None:
        """Softmax probability of each leaf, or ``None`` when the draw falls back to uniform."""
        sampling = self._sampling()
        return None if sampling is None else sampling[0].copy()

    def _propose(self) -> np.ndarray:
        sampling = self._sampling()
        if sampling is None:
            low, width = self.low, self._width
        else:
            cumulative = sampling[1]  # searchsorted(side="right") is bisect_right
            index = bisect.bisect_right(cumulative, self.rng.random() * cumulative[-1])
            leaf = self.leaves()[min(index, len(cumulative) - 1)]
            low, width = leaf.low, leaf.width
        goal = self.rng.random(self.dim)
        goal *= width
        goal += low  # low + u * width, in place
        return goal

    @property
    def n_goals(self) -> int:
        """Number of goals stored in the tree."""
        return len(self._goals)
