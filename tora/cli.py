"""Command line: ``tora scenarios | simulate | metrics | analyze | compare``.

Errors in the config or the arguments print one line naming the problem and exit 2,
writing nothing; a run that diverges prints where and exits 1.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence

from .params import ConfigError, load_config
from .scenarios import SCENARIOS, run_scenario
from .result import SimulationError

EXIT_CONFIG = 2
EXIT_DIVERGED = 1


def _cmd_scenarios(args: argparse.Namespace) -> int:
    width = max(map(len, SCENARIOS))
    for name, sc in SCENARIOS.items():
        print(f"{name:<{width}}  {sc.title}")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    cfg = load_config(args.config)
    if args.out is not None and not args.out.endswith(".npz"):
        raise ConfigError(f"--out {args.out!r}: must end in .npz")
    try:
        res = run_scenario(args.name, cfg)
    except SimulationError as exc:
        print(f"tora: {exc}", file=sys.stderr)
        return EXIT_DIVERGED
    from .metrics import metrics

    m = metrics(res)
    if args.out:
        res.save(args.out)
        print(f"wrote {args.out} ({len(res.t)} samples, signals: {', '.join(res.names)})")
    print(
        f"{args.name}: t = 0..{res.t[-1]:g} s at dt = {cfg.sim.dt:g} s; "
        f"settling x1 {m['settling_time_x1']} s, theta {m['settling_time_theta']} s; "
        f"residual x1 {m['residual_x1']:.3g} m, theta {m['residual_theta']:.3g} rad"
    )
    return 0


def _cmd_metrics(args: argparse.Namespace) -> int:
    from .metrics import diverged_metrics, metrics

    cfg = load_config(args.config)
    try:
        m = metrics(run_scenario(args.name, cfg))
    except SimulationError as exc:
        m = diverged_metrics(exc)
    if args.json:
        print(json.dumps(m, sort_keys=True))
    else:
        for key, value in m.items():
            print(f"{key:<28} {value}")
    return 0


def _cmd_analyze(args: argparse.Namespace) -> int:
    from .linear import analyze

    a = analyze(load_config(args.config))
    if args.json:
        print(json.dumps(a, sort_keys=True, allow_nan=False))
        return 0

    def poles(ps: list) -> str:
        return ", ".join(f"{re:.4g}{im:+.4g}j" for re, im in ps)

    pl = a["plant"]
    print(f"open-loop poles (x = 0): {poles(pl['open_loop_poles'])}")
    print(f"controllability rank (torque): {pl['ctrb']['rank']} of 4")
    print("observability rank by measured output: "
          + ", ".join(f"{k}: {v}" for k, v in pl["obsv_rank"].items()))  # fmt: skip
    for row in a["angles"]:
        print(f"theta = {row['theta']:.4f} rad: ctrb rank {row['ctrb']['rank']}, "
              f"b1 = {row['b1']:.3g}, cart frequency {row['cart_frequency']:.4g} rad/s")  # fmt: skip
    for o in a["observers"]:
        print(f"observer {o['axis']}: error poles {poles(o['poles'])}, zeta {o['zeta'][0]:.3f}, "
              f"2 % time {o['t2_response']:.3g} s (envelope {o['t2_envelope']:.3g} s)")  # fmt: skip
    for s in a["sliding"]:
        print(f"sliding {s['state']} (kappa {s['kappa']:g}): poles {poles(s['poles'])}, "
              f"predicted settling {s['settling_ideal']:.3g} s (w_hat = w), "
              f"{s['settling_with_observer_error']:.3g} s (with observer error)")  # fmt: skip
    lqr = a["lqr"]
    print(f"LQR gain K = {lqr['K']}")
    print(f"LQR closed-loop poles: {poles(lqr['closed_loop_poles'])}")
    print(f"SMC surface c = {a['smc']['c']}, sliding poles {poles(a['smc']['sliding_poles'])}")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import DEFAULT_NAMES, comparison_table, format_table

    for name in args.names:
        if name not in SCENARIOS:
            raise ConfigError(f"unknown scenario {name!r}; known: {', '.join(SCENARIOS)}")
    rows = comparison_table(args.names or DEFAULT_NAMES, load_config(args.config))
    if args.json:
        print(json.dumps(rows, sort_keys=True, allow_nan=False))
    else:
        print(format_table(rows))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="tora", description="DO-SMC of the TORA: simulate, measure, analyse."
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("scenarios", help="list the named runs")
    p.set_defaults(func=_cmd_scenarios)

    def named(cmd: str, help_: str) -> argparse.ArgumentParser:
        q = sub.add_parser(cmd, help=help_)
        q.add_argument("name", choices=list(SCENARIOS), metavar="NAME", help="scenario name")
        q.add_argument("--config", metavar="FILE", help="TOML file overriding parameters")
        return q

    p = named("simulate", "run one scenario")
    p.add_argument("--out", metavar="FILE.npz", help="save the trajectory")
    p.set_defaults(func=_cmd_simulate)
    p = named("metrics", "run one scenario and print its metrics")
    p.add_argument("--json", action="store_true", help="one JSON object")
    p.set_defaults(func=_cmd_metrics)
    p = sub.add_parser("analyze", help="linear analysis (python-control) of plant, observer, LQR")
    p.add_argument("--config", metavar="FILE", help="TOML file overriding parameters")
    p.add_argument("--json", action="store_true", help="one JSON object")
    p.set_defaults(func=_cmd_analyze)
    p = sub.add_parser("compare", help="comparison table of scenarios (default: P9 baselines)")
    p.add_argument("names", nargs="*", metavar="NAME", help="scenario names")
    p.add_argument("--config", metavar="FILE", help="TOML file overriding parameters")
    p.add_argument("--json", action="store_true", help="a JSON list of rows")
    p.set_defaults(func=_cmd_compare)
    for register in _EXTRA_COMMANDS:
        register(sub)
    return parser


# Later modules add subcommands here: each entry takes the subparsers object.
_EXTRA_COMMANDS: list = []


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ConfigError as exc:
        print(f"tora: {exc}", file=sys.stderr)
        return EXIT_CONFIG
