"""tora.waves: the JONSWAP spectrum, its seeded realisations, regular waves, user load
series and Froude scaling."""

import math

import numpy as np
import pytest
from scipy import integrate, signal

from tora import waves
from tora.params import ConfigError

HS, TP = 2.5, 9.0  # m, s


def _m0(Hs, Tp, gamma):
    """Zeroth moment of the spectrum by quadrature, split at the peak (the sigma switch)."""
    fp = 1.0 / Tp

    def s(f):
        return float(waves.jonswap(f, Hs, Tp, gamma))

    opts = {"epsabs": 0.0, "epsrel": 1e-11, "limit": 200}
    return integrate.quad(s, 0.0, fp, **opts)[0] + integrate.quad(s, fp, np.inf, **opts)[0]


# --------------------------------------------------------------------------- spectrum


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 5.0, 7.0])
def test_spectrum_zeroth_moment_is_hs2_over_16(gamma):
    assert _m0(HS, TP, gamma) == pytest.approx(HS**2 / 16, rel=1e-9)


def test_spectrum_zeroth_moment_on_a_plain_grid():
    # the plain trapezoid a user would write, to 20 fp: the f^-5 tail beyond loses ~1e-5
    f = np.linspace(0.0, 20.0 / TP, 200_001)
    m0 = integrate.trapezoid(waves.jonswap(f, HS, TP), f)
    assert m0 == pytest.approx(HS**2 / 16, rel=1e-4)


@pytest.mark.parametrize("gamma", [1.0, 3.3, 7.0])
def test_spectrum_peaks_at_one_over_tp(gamma):
    fp = 1.0 / TP
    f = np.linspace(0.2 * fp, 4.0 * fp, 380_001)  # step 1e-5 fp, fp on the grid
    s = waves.jonswap(f, HS, TP, gamma)
    assert f[np.argmax(s)] == pytest.approx(fp, abs=2e-5 * fp)


def test_spectrum_is_dnv_form_times_a_near_one_factor():
    # Pierson-Moskowitz (gamma = 1) in closed form, and gamma's peak ratio gamma * A_gamma
    fp = 1.0 / TP
    f = np.array([0.7, 1.0, 1.6]) * fp
    pm = 5 / 16 * HS**2 * fp**4 * f**-5 * np.exp(-1.25 * (f / fp) ** -4)
    assert waves.jonswap(f, HS, TP, 1.0) == pytest.approx(pm, rel=1e-14)
    ratio = waves.jonswap(fp, HS, TP, 3.3) / waves.jonswap(fp, HS, TP, 1.0)
    assert ratio == pytest.approx(3.3 * (1 - 0.287 * math.log(3.3)), rel=0.01)


def test_spectrum_edge_values_and_errors():
    assert waves.jonswap(0.0, HS, TP) == 0.0
    assert np.all(waves.jonswap([0.0, 1e-3], 0.0, TP) == 0.0)  # a calm sea
    with pytest.raises(ConfigError, match="f must be finite"):
        waves.jonswap([-0.1], HS, TP)
    with pytest.raises(ConfigError, match="Tp"):
        waves.jonswap(0.1, HS, 0.0)


# --------------------------------------------------------------------------- realisations


def _cross_term_sigma(comps, T):
    """Std of the mean square of a random-phase sum over a record of length T.

    The mean square over T is sum a_i^2/2 plus, per pair i < j, a_i a_j c_ij cos(psi_ij),
    c_ij = |mean over T of exp(2 pi i (f_i - f_j) t)| = |sinc((f_i - f_j) T)| and psi_ij
    uniform: a variance of sum (a_i a_j c_ij)^2 / 2 (sum-frequency terms are negligible).
    Over 20 seeds the observed scatter is 0.9 sigma (equal spacing), 1.3 sigma (jitter).
    """
    a, f = comps.a, comps.f
    i, j = np.triu_indices(len(a), 1)
    c = np.sinc((f[i] - f[j]) * T)
    return math.sqrt(np.sum((a[i] * a[j] * c) ** 2) / 2)


@pytest.mark.parametrize("spacing", ["equal", "jitter"])
def test_realised_variance_is_m0_within_sampling_error(spacing):
    T, dt = 3600.0, 0.5  # an hour; fs = 2 Hz > twice the band edge 5 fp = 0.56 Hz
    t = np.arange(0.0, T + dt / 2, dt)
    eta, comps = waves.realise(HS, TP, 3.3, t, seed=7, spacing=spacing)
    m0 = HS**2 / 16
    # the band [0.5 fp, 5 fp] holds all but ~0.2 % of m0
    assert comps.variance == pytest.approx(m0, rel=3e-3)
    assert comps.variance < m0
    sigma = _cross_term_sigma(comps, T)
    assert sigma < 0.05 * m0  # a long record: the sampling error is small
    assert abs(np.mean(eta**2) - comps.variance) < 4 * sigma + 1e-3 * m0
    assert abs(np.var(eta) - m0) < 4 * sigma + 4e-3 * m0


def test_realised_psd_peaks_at_one_over_tp():
    T, fs, nperseg = 3600.0, 2.0, 512
    t = np.arange(0.0, T, 1 / fs)
    eta, _ = waves.realise(HS, TP, 3.3, t, seed=3)
    f, p = signal.welch(eta, fs=fs, nperseg=nperseg)
    resolution = fs / nperseg  # 3.9 mHz
    assert abs(f[np.argmax(p)] - 1 / TP) <= resolution
    assert integrate.trapezoid(p, f) == pytest.approx(HS**2 / 16, rel=0.05)
    # and it follows the spectrum around the peak
    band = (f > 0.7 / TP) & (f < 1.5 / TP)
    s = waves.jonswap(f[band], HS, TP, 3.3)
    assert np.sum(p[band]) == pytest.approx(np.sum(s), rel=0.1)


def test_same_seed_same_record_other_seed_different():
    t = np.linspace(0.0, 600.0, 2001)
    a, ca = waves.realise(HS, TP, 3.3, t, seed=11)
    b, cb = waves.realise(HS, TP, 3.3, t, seed=11)
    c, _ = waves.realise(HS, TP, 3.3, t, seed=12)
    assert np.array_equal(a, b) and np.array_equal(ca.phi, cb.phi)
    assert np.max(np.abs(a - c)) > 0.5 * HS
    j1, _ = waves.realise(HS, TP, 3.3, t, seed=11, spacing="jitter")
    j2, _ = waves.realise(HS, TP, 3.3, t, seed=11, spacing="jitter")
    assert np.array_equal(j1, j2) and not np.array_equal(j1, a)


def test_elevation_at_any_time_matches_the_record():
    t = np.linspace(0.0, 300.0, 1201)
    eta, comps = waves.realise(HS, TP, 3.3, t, seed=5)
    assert waves.elevation(comps, t[17]) == pytest.approx(eta[17], abs=1e-12)
    assert isinstance(waves.elevation(comps, 1.234), float)
    tm = 0.5 * (t[1:] + t[:-1])
    assert waves.elevation(comps, tm).shape == tm.shape
    # derivatives against central differences
    h = 1e-4
    d1 = (waves.elevation(comps, tm + h) - waves.elevation(comps, tm - h)) / (2 * h)
    assert waves.elevation(comps, tm, derivative=1) == pytest.approx(d1, abs=1e-6)
    a2 = waves.elevation(comps, tm, derivative=2)
    d2 = (waves.elevation(comps, tm + h, 1) - waves.elevation(comps, tm - h, 1)) / (2 * h)
    assert a2 == pytest.approx(d2, abs=1e-6)


def test_equal_spacing_period_exceeds_the_horizon():
    comps = waves.components(HS, TP, 3.3, 0, duration=1000.0)
    df = comps.f[1] - comps.f[0]
    assert 1 / df > 1000.0
    with pytest.raises(ConfigError, match="repeats the record every"):
        waves.components(HS, TP, 3.3, 0, duration=1000.0, n_components=100)
    # jitter: any count; the frequencies stay in their bins
    comps = waves.components(HS, TP, 3.3, 0, duration=1000.0, n_components=100, spacing="jitter")
    df = (5 - 0.5) / TP / 100
    k = np.floor((comps.f - 0.5 / TP) / df)
    assert np.array_equal(k, np.arange(100))


def test_equal_spacing_repeats_after_one_over_df():
    # df = 5 mHz, P = 1/df = 200 s. With f_min / df + 1/2 an integer the centres are
    # multiples of df and the record repeats exactly; with f_min / df an integer every
    # component turns by pi: the record repeats negated (the same envelope).
    t = np.linspace(0.0, 50.0, 101)
    n, period = 40, 200.0
    for f_min, sign in ((0.0475, 1.0), (0.05, -1.0)):
        comps = waves.components(HS, 5.0, 3.3, 2, n_components=n, f_min=f_min, f_max=f_min + 0.2)
        later = waves.elevation(comps, t + period)
        assert later == pytest.approx(sign * waves.elevation(comps, t), abs=1e-9)


def test_components_errors():
    with pytest.raises(ConfigError, match="duration"):
        waves.components(HS, TP)
    with pytest.raises(ConfigError, match="spacing"):
        waves.components(HS, TP, duration=10.0, spacing="log")
    with pytest.raises(ConfigError, match="f_min"):
        waves.components(HS, TP, duration=10.0, f_min=0.3, f_max=0.2)
    with pytest.raises(ConfigError, match="seed"):
        waves.components(HS, TP, duration=10.0, seed=-1)
    with pytest.raises(ConfigError, match="n_components"):
        waves.components(HS, TP, n_components=0)
    with pytest.raises(ConfigError, match="increasing"):
        waves.realise(HS, TP, 3.3, [0.0, 0.0, 1.0])
    with pytest.raises(ConfigError, match="one length"):
        waves.WaveComponents([0.1, 0.2], [1.0], [0.0])


def test_harmonic():
    comps = waves.harmonic(1.5, 8.0, phase=0.3)
    assert len(comps) == 1 and comps.variance == pytest.approx(1.5**2 / 2)
    t = np.linspace(0.0, 40.0, 401)
    assert waves.elevation(comps, t) == pytest.approx(1.5 * np.cos(2 * np.pi * t / 8 + 0.3))
    v = waves.elevation(comps, t, derivative=1)
    assert v == pytest.approx(-1.5 * (2 * np.pi / 8) * np.sin(2 * np.pi * t / 8 + 0.3))
    force = comps.scaled(1e4)  # N/m
    assert waves.elevation(force, 2.0) == pytest.approx(1e4 * waves.elevation(comps, 2.0))
    with pytest.raises(ConfigError, match="period"):
        waves.harmonic(1.0, 0.0)
    with pytest.raises(ConfigError, match="amplitude"):
        waves.harmonic(-1.0, 5.0)


# --------------------------------------------------------------------------- user series


def _csv(tmp_path, text, name="load.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _one_line_naming(exc, path):
    message = str(exc.value)
    assert "\n" not in message and str(path) in message
    return message


def test_load_series_with_and_without_header(tmp_path):
    for text in ("t,force\n0,1\n1,3\n2,-1\n", "0, 1\n1, 3\n\n# a comment\n2, -1\n"):
        t, v = waves.load_series(_csv(tmp_path, text), t_final=2.0)
        assert np.array_equal(t, [0, 1, 2]) and np.array_equal(v, [1, 3, -1])


def test_series_at_interpolates_linearly_and_holds_the_ends():
    t, v = np.array([0.0, 1.0, 3.0]), np.array([0.0, 10.0, -10.0])
    assert waves.series_at(t, v, 0.5) == pytest.approx(5.0)
    assert isinstance(waves.series_at(t, v, 0.5), float)
    assert waves.series_at(t, v, np.array([2.0, 3.0, 3.5])) == pytest.approx([0.0, -10.0, -10.0])


def test_load_series_missing_file(tmp_path):
    path = tmp_path / "nope.csv"
    with pytest.raises(ConfigError) as exc:
        waves.load_series(path, 1.0)
    assert "no such file" in _one_line_naming(exc, path)


def test_load_series_directory(tmp_path):
    with pytest.raises(ConfigError) as exc:
        waves.load_series(tmp_path, 1.0)
    assert "not a regular file" in _one_line_naming(exc, tmp_path)


def test_load_series_unsorted_times(tmp_path):
    path = _csv(tmp_path, "t,force\n0,1\n2,3\n1,0\n3,1\n")
    with pytest.raises(ConfigError) as exc:
        waves.load_series(path, 3.0)
    assert "line 4" in _one_line_naming(exc, path) and "increase strictly" in str(exc.value)


def test_load_series_repeated_times(tmp_path):
    path = _csv(tmp_path, "0,1\n1,3\n1,4\n2,0\n")
    with pytest.raises(ConfigError) as exc:
        waves.load_series(path, 2.0)
    assert "line 3" in _one_line_naming(exc, path) and "repeated" in str(exc.value)


@pytest.mark.parametrize("bad", ["nan", "inf", "-inf"])
def test_load_series_non_finite(tmp_path, bad):
    path = _csv(tmp_path, f"t,force\n0,1\n1,{bad}\n2,0\n")
    with pytest.raises(ConfigError) as exc:
        waves.load_series(path, 2.0)
    assert "non-finite" in _one_line_naming(exc, path)


@pytest.mark.parametrize("text", ["t,force\n", "t,force\n0,1\n", "", "0,1\n"])
def test_load_series_fewer_than_two_rows(tmp_path, text):
    path = _csv(tmp_path, text)
    with pytest.raises(ConfigError) as exc:
        waves.load_series(path, 1.0)
    assert "at least 2" in _one_line_naming(exc, path)


def test_load_series_shorter_than_the_horizon(tmp_path):
    path = _csv(tmp_path, "0,1\n5,2\n")
    with pytest.raises(ConfigError) as exc:
        waves.load_series(path, 10.0)
    message = _one_line_naming(exc, path)
    assert "before the horizon t_final = 10 s" in message
    waves.load_series(path, 5.0)  # exactly reaching it is fine


def test_load_series_starting_after_zero(tmp_path):
    path = _csv(tmp_path, "1,1\n5,2\n")
    with pytest.raises(ConfigError) as exc:
        waves.load_series(path, 5.0)
    assert "starts at t = 1 s" in _one_line_naming(exc, path)


@pytest.mark.parametrize(
    ("text", "what"),
    [("0,1\n1,2,3\n", "expected 2 columns"), ("0,1\n1,abc\n", "not two numbers")],
)
def test_load_series_bad_rows(tmp_path, text, what):
    path = _csv(tmp_path, text)
    with pytest.raises(ConfigError) as exc:
        waves.load_series(path, 1.0)
    assert what in _one_line_naming(exc, path) and "line 2" in str(exc.value)


# --------------------------------------------------------------------------- sea state


@pytest.mark.parametrize(
    ("Hs", "Tp", "gamma", "what"),
    [
        (2.0, 0.0, 3.3, "Tp = 0.0 s: must be > 0"),
        (2.0, -3.0, 3.3, "Tp = -3.0 s: must be > 0"),
        (-0.1, 8.0, 3.3, "Hs = -0.1 m: must be >= 0"),
        (2.0, 8.0, 0.5, "gamma = 0.5: must be >= 1"),
        (float("nan"), 8.0, 3.3, "Hs = nan m: must be finite"),
        (2.0, float("inf"), 3.3, "Tp = inf s: must be finite"),
        (2.0, 8.0, float("nan"), "gamma = nan: must be finite"),
        (2.0, "8", 3.3, "Tp = '8': must be a number"),
        (True, 8.0, 3.3, "Hs = True: must be a number"),
    ],
)
def test_validate_sea_state_errors(Hs, Tp, gamma, what):
    with pytest.raises(ConfigError) as exc:
        waves.validate_sea_state(Hs, Tp, gamma)
    message = str(exc.value)
    assert "\n" not in message and message.startswith("config: [waves] ")
    assert what in message


def test_validate_sea_state_accepts_and_returns_floats():
    assert waves.validate_sea_state(2, 8, 1) == (2.0, 8.0, 1.0)
    assert waves.validate_sea_state(0.0, 8.0) == (0.0, 8.0, 3.3)  # calm sea


# --------------------------------------------------------------------------- Froude scaling


def test_froude_exponents():
    lam = 50.0
    expected = {"length": lam, "time": lam**0.5, "frequency": lam**-0.5, "mass": lam**3,
                "force": lam**3, "stiffness": lam**2}  # fmt: skip
    for kind, factor in expected.items():
        assert waves.froude_scale(1.0, kind, lam) == pytest.approx(factor, rel=1e-14)
    # consistency: stiffness = force / length, frequency = 1 / time, sqrt(k/m) a frequency
    e = waves.FROUDE_EXPONENTS
    assert e["stiffness"] == e["force"] - e["length"]
    assert e["frequency"] == -e["time"]
    assert (e["stiffness"] - e["mass"]) / 2 == e["frequency"]
    assert e["power"] == e["energy"] - e["time"] and e["moment"] == e["force"] + e["length"]


@pytest.mark.parametrize("kind", sorted(waves.FROUDE_EXPONENTS))
def test_froude_round_trip(kind):
    values = np.array([0.3, -2.0, 186.3])
    back = waves.froude_scale(waves.froude_scale(values, kind, 40.0), kind, 1 / 40.0)
    assert back == pytest.approx(values, rel=1e-13)
    assert waves.froude_scale(waves.froude_scale(2.0, kind, 7.0), kind, 1 / 7.0) == pytest.approx(
        2.0
    )


def test_froude_errors():
    with pytest.raises(ConfigError, match="kind = 'speed'"):
        waves.froude_scale(1.0, "speed", 10.0)
    with pytest.raises(ConfigError, match="lam"):
        waves.froude_scale(1.0, "length", 0.0)
