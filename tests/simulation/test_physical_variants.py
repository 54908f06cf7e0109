"""The statistics of benchmarks/physical_variants.py: per-target TV and its permutation test."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "benchmarks" / "physical_variants.py"


@pytest.fixture(scope="module")
def pv():
    spec = importlib.util.spec_from_file_location("physical_variants", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        del sys.modules[spec.name]


def test_row_tv_known_values(pv):
    a = np.array([[1, 1, 2, 2], [5, 5, 5, 5], [3, 4, 3, 4], [-1, 7, 7, 7]])
    b = np.array([[1, 1, 1, 1], [5, 5, 5, 5], [8, 9, 8, 9], [7, -1, 7, 7]])
    np.testing.assert_allclose(pv.row_tv(a, b), [0.5, 0.0, 1.0, 0.0])
    # unequal sample sizes: {0: 1/2, 1: 1/2} against {0: 3/4, 1: 1/4}
    np.testing.assert_allclose(pv.row_tv(np.array([[0, 1]]), np.array([[0, 0, 0, 1]])), [0.25])


def test_local_codes_renumber_each_row(pv):
    codes = pv.local_codes(np.array([[40, -1, 40, 7], [3, 3, 3, 3]]))
    np.testing.assert_array_equal(codes, [[2, 0, 2, 1], [0, 0, 0, 0]])


def categorical(rng, probs, k):
    """``(n, k)`` draws, row i from the categorical ``probs[i]`` over labels 0..m-1."""
    cum = np.cumsum(probs, axis=1)
    return (rng.random((len(probs), k, 1)) > cum[:, None, :]).sum(axis=2)


def test_permutation_p_is_uniform_under_the_null_and_small_under_a_change(pv):
    rng = np.random.default_rng(3)
    n, k = 60, 8
    ps = []
    for _ in range(30):
        probs = rng.dirichlet(np.full(4, 0.5), size=n)
        a, b = categorical(rng, probs, k), categorical(rng, probs, k)
        test = pv.permutation_test(a, b, n_perm=199, rng=rng)
        assert test.mean_tv == pytest.approx(pv.row_tv(a, b).mean())
        ps.append(test.p)
    # exchangeable samples: p roughly uniform (mean 0.5, about 10 % below 0.1)
    assert 0.35 < np.mean(ps) < 0.65
    assert np.mean(np.array(ps) < 0.1) < 0.25
    probs = rng.dirichlet(np.full(4, 0.5), size=n)
    shifted = 0.6 * probs + 0.4 * np.roll(probs, 1, axis=1)  # every row moved a little
    a, b = categorical(rng, probs, k), categorical(rng, shifted, k)
    test = pv.permutation_test(a, b, n_perm=999, rng=rng)
    assert test.p < 0.01
    assert test.mean_tv > test.null_mean


def test_histogram_agreement(pv):
    a = np.array([[0, 1, 1, -1], [2, 2, -1, -1]])
    r, tv = pv.histogram_agreement(a, a[::-1])
    assert (r, tv) == (pytest.approx(1.0), pytest.approx(0.0))
    r, tv = pv.histogram_agreement(a, a + 10 * (a >= 0))  # same counts on other taxels
    assert tv == pytest.approx(1.0)
    assert r < 0
    assert pv.distinct_taxels(a) == pytest.approx(1.5)


def test_permutation_p_counts_ties_and_the_observed_value(pv):
    rng = np.random.default_rng(0)
    same = np.zeros((20, 4), dtype=int)  # one outcome everywhere: every relabelling ties
    assert pv.permutation_test(same, same, n_perm=99, rng=rng).p == 1.0
    apart = pv.permutation_test(same, same + 1, n_perm=99, rng=rng)  # no relabelling reaches it
    assert (apart.mean_tv, apart.p) == (1.0, pytest.approx(1 / 100))
