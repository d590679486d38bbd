"""Index layout shared by the compiled code: closed-loop state, parameter vector, signals.

The compiled simulator works on flat float arrays; this module is the single place
that says which slot holds what. Python code converts a :class:`~tora.params.Config`
into the parameter vector with :func:`pack`.
"""

from __future__ import annotations

import numpy as np

from .params import Config

# --- closed-loop state ------------------------------------------------------------
# The plant, then every controller-internal state; a law leaves unused slots constant.
STATE_NAMES = (
    "x1", "x2", "x3", "x4",            # plant, eq. (2)
    "z_x1", "z_x2",                    # cart observer z_x, eq. (29)
    "z_theta1", "z_theta2",            # rotor observer z_theta, eq. (30)
    "d_x0", "d_x1",                    # cart differentiator (10): z0, z1 (= xi_x)
    "d_theta0", "d_theta1",            # rotor differentiator (23)
    "int_x1", "int_x3",                # integrals in (5), (21)
    "E",                               # super-twisting state of (31)
    "int_s",                           # integral state of the ISMC baseline
)  # fmt: skip
S_X1, S_X2, S_X3, S_X4 = 0, 1, 2, 3
S_ZX = 4
S_ZTH = 6
S_DX = 8
S_DTH = 10
S_IX1 = 12
S_IX3 = 13
S_E = 14
S_IS = 15
N_STATE = len(STATE_NAMES)

# --- recorded signals besides the state ---------------------------------------------
SIGNAL_NAMES = (
    "u", "u_x", "u_theta",
    "w_x", "w_theta", "w_hat_x", "w_hat_theta",
    "xi_x", "xi_theta",
    "sigma_x", "sigma_theta", "sigma_T",
)  # fmt: skip
Y_U, Y_UX, Y_UTH, Y_WX, Y_WTH, Y_WHX, Y_WHTH, Y_XIX, Y_XITH, Y_SX, Y_STH, Y_ST = range(12)
N_SIGNAL = len(SIGNAL_NAMES)

# --- parameter vector ----------------------------------------------------------------
_PACKED_TABLES = ("plant", "smc", "observer", "differentiator", "disturbance", "baselines")
_DERIVED = (
    "u_max", "boundary_layer", "state_bound",
    "b1_min", "den_single_min",        # singularity guards (absolute, from singular_tol)
    "lqr_k1", "lqr_k2", "lqr_k3", "lqr_k4",
    # the two observer instances as data, Chen's general form: A (2x2, row-major), K (2), C (2)
    "obs_x.A00", "obs_x.A01", "obs_x.A10", "obs_x.A11", "obs_x.K0", "obs_x.K1", "obs_x.C0", "obs_x.C1",
    "obs_theta.A00", "obs_theta.A01", "obs_theta.A10", "obs_theta.A11",
    "obs_theta.K0", "obs_theta.K1", "obs_theta.C0", "obs_theta.C1",
)  # fmt: skip


def _param_names() -> tuple[str, ...]:
    cfg = Config()
    names = []
    for table in _PACKED_TABLES:
        names += [f"{table}.{k}" for k in getattr(cfg, table).to_dict()]
    return (*names, *_DERIVED)


PARAM_NAMES = _param_names()
_P = {name: i for i, name in enumerate(PARAM_NAMES)}
N_PARAM = len(PARAM_NAMES)

P_ME, P_MX, P_KX, P_I, P_L = (_P[f"plant.{k}"] for k in ("m_e", "M_x", "k_x", "I", "l"))
P_C1, P_C2, P_C3, P_C4, P_C5, P_C6 = (_P[f"smc.c{i}"] for i in range(1, 7))
P_SX, P_TX, P_STH, P_TTH = (_P[f"smc.{k}"] for k in ("s_x", "t_x", "s_theta", "t_theta"))
P_GAMX, P_GAMTH = _P["smc.gamma_x"], _P["smc.gamma_theta"]
P_GX, P_GTH, P_GT, P_GT1, P_GT2 = (
    _P[f"smc.{k}"] for k in ("G_x", "G_theta", "G_T", "G_T1", "G_T2")
)
P_K1, P_K2, P_K3, P_K4 = (_P[f"observer.k{i}"] for i in range(1, 5))
P_OMEGA = _P["observer.omega"]
P_G0, P_G1, P_G2, P_G3 = (_P[f"differentiator.g{i}"] for i in range(4))
P_AX, P_ATH, P_FREQ, P_PHX, P_PHTH = (
    _P[f"disturbance.{k}"]
    for k in ("amplitude_x", "amplitude_theta", "frequency", "phase_x", "phase_theta")
)
P_SMC_LX, P_SMC_LTH, P_SMC_ALPHA, P_SMC_G, P_SMC_K = (
    _P[f"baselines.smc_{k}"] for k in ("lambda_x", "lambda_theta", "alpha", "G", "k")
)
P_UMAX, P_BL, P_BOUND = _P["u_max"], _P["boundary_layer"], _P["state_bound"]
P_B1_MIN, P_DEN_MIN = _P["b1_min"], _P["den_single_min"]
P_LQR = _P["lqr_k1"]
P_OBSX, P_OBSTH = _P["obs_x.A00"], _P["obs_theta.A00"]  # offsets of the observer blocks
EXO_N = 2  # dimension of the harmonic exosystem

# --- control laws ----------------------------------------------------------------------
LAW_NONE = 0  # u = 0
LAW_SEPARATE = 1  # (11) on subsystem (3) and (22) on subsystem (4): idealised, NOTES item 4
LAW_SINGLE = 2  # (27) on the real plant
LAW_SUPERTWIST = 3  # (31) on the real plant
LAW_UX = 4  # (11) alone on the real plant
LAW_UTHETA = 5  # (22) alone on the real plant
LAW_LQR = 6  # u = -K x
LAW_SMC = 7  # conventional hierarchical SMC, linear surfaces, no observer
LAW_ISMC = 8  # integral SMC, no observer
LAWS = {
    "none": LAW_NONE,
    "separate": LAW_SEPARATE,
    "single": LAW_SINGLE,
    "supertwisting": LAW_SUPERTWIST,
    "ux": LAW_UX,
    "utheta": LAW_UTHETA,
    "lqr": LAW_LQR,
    "smc": LAW_SMC,
    "ismc": LAW_ISMC,
}


def param_index(name: str) -> int:
    """Slot of ``"table.key"`` (or a derived name) in the parameter vector."""
    return _P[name]


def pack(config: Config, lqr_gain: np.ndarray | None = None) -> np.ndarray:
    """Flatten a config into the parameter vector the compiled code reads.

    Parameters
    ----------
    config : Config
    lqr_gain : array of shape (4,), optional
        State-feedback gain for the LQR baseline (computed by :mod:`tora.linear`).
    """
    from . import plant  # late: plant imports layout

    p = np.zeros(N_PARAM)
    for table in _PACKED_TABLES:
        for key, value in getattr(config, table).to_dict().items():
            p[_P[f"{table}.{key}"]] = value
    sim = config.sim
    p[P_UMAX] = sim.u_max
    p[P_BL] = sim.boundary_layer
    p[P_BOUND] = sim.state_bound
    _f1, b1, _f2, b2 = plant.eq2_terms(0.0, 0.0, 0.0, 0.0, p)
    smc = config.smc
    p[P_B1_MIN] = sim.singular_tol * abs(b1)
    p[P_DEN_MIN] = sim.singular_tol * abs(smc.c2 * b1 + smc.c5 * b2)
    from .observer import observers

    for offset, obs in zip((P_OBSX, P_OBSTH), observers(config), strict=True):
        p[offset : offset + 4] = obs.A.ravel()
        p[offset + 4 : offset + 6] = obs.K
        p[offset + 6 : offset + 8] = obs.C
    if lqr_gain is not None:
        p[P_LQR : P_LQR + 4] = np.asarray(lqr_gain, dtype=float).ravel()
    return p
