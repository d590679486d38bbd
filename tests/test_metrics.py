import numpy as np
import pytest

from tora.metrics import chattering, peak, residual, rms, settling_time

t = np.linspace(0, 20, 20001)


def test_settling_time_of_an_exponential():
    # |e^{-t}| > 0.02 until t = ln 50
    assert settling_time(t, np.exp(-t)) == pytest.approx(np.log(50), abs=1e-3)


def test_settling_time_of_a_decaying_oscillation_uses_the_envelope():
    s = np.exp(-0.5 * t) * np.cos(3 * t)
    ts = settling_time(t, s)
    assert np.log(50) / 0.5 - 0.7 < ts <= np.log(50) / 0.5
    assert np.all(np.abs(s[t > ts]) <= 0.02)


def test_never_settles_is_none_and_never_leaves_is_zero():
    assert settling_time(t, np.cos(t)) is None
    assert settling_time(t, np.zeros_like(t) + 1.0, band=2.0) == 0.0


def test_residual_peak_rms():
    s = np.where(t < 18, 5.0, 0.1) * np.sin(2 * np.pi * t)
    assert residual(t, s) == pytest.approx(0.1, rel=1e-3)
    assert peak(s) == pytest.approx(5.0, rel=1e-3)
    assert rms(np.sin(2 * np.pi * t)) == pytest.approx(1 / np.sqrt(2), rel=1e-3)


def test_chattering_of_a_sine_and_of_a_switching_signal():
    # total variation of a sin(w t) per second is 2 a w / pi
    assert chattering(t, 0.5 * np.sin(2 * t)) == pytest.approx(2 * 0.5 * 2 / np.pi, rel=1e-2)
    sw = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)
    assert chattering(t, sw) == pytest.approx(2.0 * (t.size - 1) / 20.0, rel=1e-9)


# --- hand-made signals: every expected value is worked out by hand ------------------------
def test_settling_time_is_the_time_of_the_last_sample_outside_the_band():
    """Documented: the last time |s| > band (band = 2 % of |s(0)|): that sample's own time."""
    tt = np.arange(1001) / 100.0  # 0 .. 10 s, exact multiples of 0.01
    s = np.full(tt.size, 0.01)  # inside the band of s(0) = -2: 0.04
    s[0] = -2.0
    k = 637
    s[[100, 300, k]] = [0.5, 1.0, -0.0401]  # the last one outside is negative: |s| counts
    s[k + 5] = -0.04  # on the band is inside (|s| > band, strictly)
    assert settling_time(tt, s) == tt[k] == 6.37
    s[-1] = 0.05  # outside at the last sample: not settled within the horizon
    assert settling_time(tt, s) is None


def test_residual_of_a_negative_signal_is_its_largest_magnitude_in_the_window():
    tt = np.arange(20001) / 1000.0  # 0 .. 20 s; the 2 s window starts at exactly 18 s
    s = np.where(tt < 18.0, -1.5, -(1.0 - 0.1 * (tt - 18.0)))  # -1.5 before, -1.0 .. -0.8 in
    assert residual(tt, s) == 1.0  # positive, at the window's first sample (t = 18 s)
    assert residual(tt, s, window=2.5) == 1.5  # a longer window reaches the earlier part


def test_peak_and_rms_of_a_sine_over_whole_periods():
    """A sin(2 pi f t), 40 samples per period over 5 periods (endpoint excluded): the samples
    include the crests, and the mean of sin^2 over equally spaced phases is exactly 1/2."""
    a, f, per = 0.7, 3.0, 40
    tt = np.arange(5 * per) / (per * f)
    s = a * np.sin(2 * np.pi * f * tt)
    assert peak(s) == pytest.approx(a, rel=1e-15)
    assert rms(s) == pytest.approx(a / np.sqrt(2), rel=1e-14)
    assert peak(-3.0 + 0 * s) == 3.0 and rms(-3.0 + 0 * s) == 3.0


def test_chattering_is_the_total_variation_per_second():
    tt = np.arange(6) * 0.5  # 0 .. 2.5 s
    s = np.array([0.0, 1.0, -1.0, 2.0, 2.0, 0.0])  # steps 1, 2, 3, 0, 2: total 8
    assert chattering(tt, s) == pytest.approx(8 / 2.5, rel=1e-15)
    # from 1 s on: -1, 2, 2, 0 over 1.5 s: steps 3, 0, 2
    assert chattering(tt, s, start=1.0) == pytest.approx(5 / 1.5, rel=1e-15)
    assert chattering(tt, s, start=2.5) == 0.0  # one sample: no variation to measure
