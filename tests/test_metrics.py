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
