import math

import pytest

from tora.params import Config, ConfigError, Plant, Sim, Smc, load_config


def test_defaults_are_the_papers_values(paper):
    assert (paper.plant.m_e, paper.plant.M_x, paper.plant.k_x) == (0.096, 1.3608, 186.3)
    assert (paper.plant.I, paper.plant.l) == (0.0002175, 0.0592)
    s = paper.smc
    assert (s.c1, s.c2, s.c3, s.c4, s.c5, s.c6) == (40, 40, 40, 35, 0.7, 35)
    assert (s.s_x, s.t_x, s.gamma_x, s.gamma_theta) == (111, 109, 1, 2)
    assert (s.G_x, s.G_theta, s.G_T) == (50, 50, 100)
    o = paper.observer
    assert (o.k1, o.k2, o.k3, o.k4, o.omega) == (5, 5, 8, 8, 2)
    assert paper.initial.as_tuple() == (0.1, 0.0, math.pi / 12, 0.0)
    assert paper.sim.dt == 1e-4


@pytest.mark.parametrize("value", [-1.0, 0.0, math.inf, math.nan])
def test_nonpositive_or_nonfinite_plant_value_is_named(value):
    with pytest.raises(ConfigError, match=r"\[plant\] m_e = .*must be finite and > 0"):
        Plant(m_e=value)


def test_unknown_key_and_table_are_rejected():
    with pytest.raises(ConfigError, match="unknown key 'mass'"):
        Config.from_dict({"plant": {"mass": 1.0}})
    with pytest.raises(ConfigError, match=r"unknown table \[plants\]"):
        Config.from_dict({"plants": {}})


def test_non_number_is_rejected():
    with pytest.raises(ConfigError, match=r"\[plant\] k_x = 'stiff'"):
        Config.from_dict({"plant": {"k_x": "stiff"}})


def test_cross_field_rules():
    with pytest.raises(ConfigError, match="odd integer"):
        Smc(s_x=110)
    with pytest.raises(ConfigError, match="1 < s/t < 2"):
        Smc(s_x=109, t_x=111)
    with pytest.raises(ConfigError, match="multiple of dt"):
        Sim(dt=1e-4, dt_out=1.5e-4)


def test_toml_round_trip(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[plant]\nm_e = 0.1\n[sim]\nu_max = inf\nt_final = 5\n")
    cfg = load_config(path)
    assert cfg.plant.m_e == 0.1 and cfg.sim.t_final == 5 and math.isinf(cfg.sim.u_max)
    assert cfg.hash() != Config().hash()
    assert Config.from_dict(cfg.to_dict()) == cfg


def test_bad_toml_names_the_file(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text("[plant\n")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(path)
