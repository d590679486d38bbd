"""Names and slots of the compiled code's flat arrays: closed-loop state, signals, parameters.

Every index below is derived from a tuple of names and checked at import, so a slot can
be moved only by editing its name tuple. The conversion between a
:class:`~tora.params.Config` and these arrays lives in :mod:`tora.bridge`; this module only
says which slot holds what (it imports nothing of tora but the parameter tables).

The closed-loop state is the *core* (plant, observers, differentiators) followed by the
law's own states (integrals of its surfaces, a super-twisting state, ...) and the
structure's (:mod:`tora.structures`): each law and structure declares them, so a kernel
built for a law on a structure (:mod:`tora.kernel`) has exactly the states it integrates.
"""

from __future__ import annotations

from .params import Disturbance, Noise, Plant


def slots(names: tuple[str, ...]) -> dict[str, int]:
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise AssertionError(f"duplicate slot names: {dup}")
    return {name: i for i, name in enumerate(names)}


# --- closed-loop state: the core, then the law's states ---------------------------------
CORE_STATES = (
    "x1", "x2", "x3", "x4",            # plant, eq. (2)
    "z_x1", "z_x2",                    # cart observer z_x, eq. (29)
    "z_theta1", "z_theta2",            # rotor observer z_theta, eq. (30)
    "d_x0", "d_x1",                    # cart differentiator (10): z0, z1 (= xi_x)
    "d_theta0", "d_theta1",            # rotor differentiator (23)
)  # fmt: skip
_S = slots(CORE_STATES)
S_X1, S_X2, S_X3, S_X4 = (_S[n] for n in ("x1", "x2", "x3", "x4"))
S_ZX, S_ZTH = _S["z_x1"], _S["z_theta1"]
S_DX, S_DTH = _S["d_x0"], _S["d_theta0"]
N_PLANT = 4
N_CORE = len(CORE_STATES)
S_LAW = N_CORE  # the law's first own state
assert S_ZX + 1 == _S["z_x2"] and S_ZTH + 1 == _S["z_theta2"]
assert S_DX + 1 == _S["d_x1"] and S_DTH + 1 == _S["d_theta1"]

# the differentiators' derivative estimates are states; these signal names alias them
ALIASES = {"xi_x": "d_x1", "xi_theta": "d_theta1"}

# --- recorded signals: the core, then the law's signals ----------------------------------
CORE_SIGNALS = ("u", "w_x", "w_theta", "w_hat_x", "w_hat_theta")
_Y = slots(CORE_SIGNALS)
Y_U, Y_WX, Y_WTH, Y_WHX, Y_WHTH = (_Y[n] for n in CORE_SIGNALS)
N_CORE_SIGNAL = len(CORE_SIGNALS)
Y_LAW = N_CORE_SIGNAL  # the law's first own signal

# --- what a law sees: the controller's input vector ``y`` ---------------------------------
# The first eight entries are the contract of tora.register_law; the [model] parameters
# follow them so that tora.laws.model_terms(y) can evaluate eq. (2) at the measured state,
# then the states the structure declares measured (tora.structures; none on the ground).
LAW_INPUTS = (
    "x1", "x2", "x3", "x4",
    "w_hat_x", "w_hat_theta", "dw_hat_x", "dw_hat_theta",
)  # fmt: skip
MODEL_KEYS = tuple(Plant.__dataclass_fields__)  # m_e, M_x, k_x, I, l
CONTROLLER_INPUTS = (*LAW_INPUTS, *(f"model.{k}" for k in MODEL_KEYS))
_C = slots(CONTROLLER_INPUTS)
C_X1, C_X2, C_X3, C_X4 = (_C[n] for n in ("x1", "x2", "x3", "x4"))
C_WHX, C_WHTH, C_DWHX, C_DWHTH = (
    _C[n] for n in ("w_hat_x", "w_hat_theta", "dw_hat_x", "dw_hat_theta")
)
C_MODEL = _C["model.m_e"]
C_MEASURED = len(CONTROLLER_INPUTS)  # the structure's measured states follow
N_CONTROLLER_INPUT = len(CONTROLLER_INPUTS)  # without the structure's
N_LAW_INPUT = len(LAW_INPUTS)

# --- the core parameter vector (one per trajectory) ------------------------------------
# Offsets of a plant block: eq2_terms(x1, x2, x3, x4, p, o) reads p[o + PLANT_*].
_PL = slots(MODEL_KEYS)
PLANT_ME, PLANT_MX, PLANT_KX, PLANT_I, PLANT_L = (_PL[k] for k in ("m_e", "M_x", "k_x", "I", "l"))
OBSERVER_BLOCK = ("A00", "A01", "A10", "A11", "K0", "K1", "C0", "C1")  # Chen's form, 2x2 A
CORE_PARAMS = (
    *(f"plant.{k}" for k in MODEL_KEYS),          # the truth that is integrated
    *(f"model.{k}" for k in MODEL_KEYS),          # what the controller believes
    *(f"disturbance.{k}" for k in Disturbance.__dataclass_fields__),
    *(f"obs_x.{k}" for k in OBSERVER_BLOCK),
    *(f"obs_theta.{k}" for k in OBSERVER_BLOCK),
    "differentiator.g0", "differentiator.g1", "differentiator.g2", "differentiator.g3",
    "sim.u_max", "sim.state_bound",
    *(f"noise.{k}" for k in Noise.__dataclass_fields__),
)  # fmt: skip
_P = slots(CORE_PARAMS)
P_PLANT, P_MODEL = _P["plant.m_e"], _P["model.m_e"]
assert P_PLANT == 0  # a lone plant block is a valid vector for tora.plant.plant_rhs
P_AX, P_ATH, P_FREQ, P_PHX, P_PHTH = (
    _P[f"disturbance.{k}"]
    for k in ("amplitude_x", "amplitude_theta", "frequency", "phase_x", "phase_theta")
)
P_OBSX, P_OBSTH = _P["obs_x.A00"], _P["obs_theta.A00"]
P_G0, P_G1, P_G2, P_G3 = (_P[f"differentiator.g{i}"] for i in range(4))
P_UMAX, P_BOUND = _P["sim.u_max"], _P["sim.state_bound"]
P_NOISE_STD = _P["noise.std_x1"]  # std_x1..std_x4 follow
P_NOISE_SEED = _P["noise.seed"]
N_PARAM = len(CORE_PARAMS)
P_STRUCTURE = N_PARAM  # the structure's parameter block follows the core (tora.structures)
for _block, _o in (("plant", P_PLANT), ("model", P_MODEL)):
    assert [CORE_PARAMS[_o + i] for i in range(len(MODEL_KEYS))] == [
        f"{_block}.{k}" for k in MODEL_KEYS
    ]
assert [CORE_PARAMS[P_OBSTH + i] for i in range(8)] == [f"obs_theta.{k}" for k in OBSERVER_BLOCK]
assert [CORE_PARAMS[P_NOISE_STD + i] for i in range(4)] == [f"noise.std_x{i}" for i in range(1, 5)]
EXO_N = 2  # dimension of the harmonic exosystem

# --- status codes returned by the compiled code ------------------------------------------
STATUSES = ("ok", "nonfinite", "bound", "singular", "bad_torque", "tiny_step")
_ST = slots(STATUSES)
OK, NONFINITE, BOUND, SINGULAR, BAD_TORQUE, TINY_STEP = (_ST[n] for n in STATUSES)
STATUS_TEXT = {
    OK: "ok",
    NONFINITE: "state became non-finite",
    BOUND: "state exceeded the bound [sim] state_bound",
    SINGULAR: "control law denominator near zero (singularity)",
    BAD_TORQUE: "the control law returned a non-finite torque",
    TINY_STEP: "rk45: the step size fell below 1e-12 t (a stiff or discontinuous loop)",
}
