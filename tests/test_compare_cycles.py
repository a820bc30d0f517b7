"""Cycle detection on a noisy synthetic sawtooth with known peaks."""
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from compare.metrics import detect_cycles, fbar_max, indentation_fmax


def sawtooth(peaks, points_per_cycle=200, noise=0.0, seed=0, floor=0.3):
    """Linear rise from a common trough (floor x the smallest peak) to each peak, then an abrupt drop (a chip)."""
    rng = np.random.default_rng(seed)
    low = floor * min(peaks)
    parts = [np.linspace(low, p, points_per_cycle) for p in peaks]
    f = np.concatenate(parts + [np.full(20, low)])
    return f + rng.normal(0.0, noise, f.size), np.cumsum([points_per_cycle] * len(peaks)) - 1


@settings(max_examples=50, deadline=None)
@given(peaks=st.lists(st.floats(600.0, 2200.0), min_size=2, max_size=12), seed=st.integers(0, 10_000))
def test_known_peaks_found_with_noise(peaks, seed):
    noise = 20.0                      # N, 1-3 % of the peaks, as in a DEM force signal after filtering
    f, where = sawtooth(peaks, noise=noise, seed=seed)
    cyc = detect_cycles(f, drop_fraction=0.3)
    assert cyc.count == len(peaks)
    # each detected peak within a few noise amplitudes of the true one, and at the right place
    assert np.allclose(f[cyc.peaks], peaks, atol=5 * noise)
    # the largest sample of a noisy ramp may come a little before the true peak: within a quarter cycle
    assert np.all(np.abs(cyc.peaks - where) <= 50)
    fmax, _ = fbar_max(f)
    assert fmax == pytest.approx(np.mean(peaks), abs=5 * noise)


def test_noise_alone_is_not_a_cycle():
    rng = np.random.default_rng(1)
    f = 1000.0 + rng.normal(0.0, 30.0, 5000)
    assert detect_cycles(f).count == 0


def test_indentation_fmax_is_the_first_peak_not_the_largest():
    f, _ = sawtooth([1500.0, 2500.0], noise=0.0)
    fmax, i, chipped = indentation_fmax(f)
    assert chipped and fmax == pytest.approx(1500.0) and i == 199


def test_indentation_without_chip_reports_max():
    f = np.linspace(0, 1000, 100)
    fmax, i, chipped = indentation_fmax(f)
    assert not chipped and fmax == 1000.0


def test_indentation_fmax_at_the_solver_reported_chip():
    # the chip separates at index 6: with the solver's chip index fmax is the largest force up to it
    # (not the later, larger one, and not an earlier dip's peak)
    f = np.array([0.0, 1.0, 1.2, 0.7, 1.5, 2.0, 2.4, 0.5, 3.0])
    fmax, i, chipped = indentation_fmax(f, chip_index=6)
    assert (fmax, i, chipped) == (2.4, 6, True)
