"""Command line: ``tora scenarios | simulate | metrics``.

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
from .sim import SimulationError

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
