"""The ``sweep`` and ``envelope`` subcommands (:mod:`dcm_drake.sweep` on Dask).

    python -m dcm_drake sweep SPEC.yaml --out DIR [--workers N] [--scheduler ADDRESS]
    python -m dcm_drake envelope [--robot R] [--directions 8] [--phases 0.2 0.5 0.8]
        [--step-adjustment both] [--workers N] [--scheduler ADDRESS] --out DIR
"""

from __future__ import annotations

import sys


def add_sweep_commands(subparsers, parents=()) -> None:
    """Registers ``sweep`` and ``envelope`` on the CLI's subparsers (``parents``: options every
    command shares, e.g. ``--debug``)."""
    sweep = subparsers.add_parser("sweep", help="run a sweep spec (grid of scenario fields) on Dask", parents=list(parents))
    sweep.add_argument("spec", help="sweep spec YAML (base scenario, grid, push axes)")
    _add_dask_arguments(sweep)
    sweep.set_defaults(handler=_sweep)
    envelope = subparsers.add_parser("envelope", help="the push-recovery envelope (bisection per direction and phase) on Dask",
                                     parents=list(parents))
    envelope.add_argument("--robot", metavar="NAME|PATH",
                          help="the robot (walk_push_lateral resolved for it: sizes and the push per kg scaled)")
    envelope.add_argument("--directions", type=int, default=8, help="evenly spaced push directions (default 8)")
    envelope.add_argument("--angles", type=float, nargs="+", metavar="DEG", help="explicit push directions [deg] instead")
    envelope.add_argument("--phases", type=float, nargs="+", default=[0.2, 0.5, 0.8], help="phases of the left single support")
    envelope.add_argument("--step-adjustment", choices=("both", "on", "off"), default="both")
    envelope.add_argument("--iterations", type=int, default=5, help="bisection steps (resolution max-impulse / 2^N)")
    envelope.add_argument("--max-impulse", type=float, default=60.0, help="bisection upper end [N s], assumed fatal")
    envelope.add_argument("--check", type=float, nargs="*", default=[0.5, 0.75, 0.9],
                          help="also try these fractions of each result (survival need not be monotonic)")
    _add_dask_arguments(envelope)
    envelope.set_defaults(handler=_envelope)


def _add_dask_arguments(parser) -> None:
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory (resumes from its records)")
    where = parser.add_mutually_exclusive_group()
    where.add_argument("--workers", type=int, help="LocalCluster worker processes (default: one per core)")
    where.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, e.g. tcp://host:8786")
    parser.add_argument("--quiet", action="store_true", help="no progress bar")


def _rejecting_bad_input(command):
    """A bad spec or option ends the command with its message (exit 2) before anything runs."""

    def handler(args) -> int:
        try:
            spec = command(args)
        except (ValueError, FileNotFoundError) as error:
            print(f"error: {error}", file=sys.stderr)
            return 2
        return _run(spec, args)

    return handler


@_rejecting_bad_input
def _sweep(args):
    from dcm_drake.sweep import load_spec

    _check_workers(args)
    return load_spec(args.spec)


@_rejecting_bad_input
def _envelope(args):
    from dcm_drake.sweep import Bisection, envelope_spec

    _check_workers(args)
    bisect = Bisection(max_N_s=args.max_impulse, iterations=args.iterations, check=list(args.check))
    return envelope_spec(args.robot, args.directions, args.phases, args.step_adjustment, bisect, args.angles)


def _check_workers(args) -> None:
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers: need at least 1, got {args.workers}")


def _run(spec, args) -> int:
    from dcm_drake.sweep import run_sweep
    from dcm_drake.sweep_output import summary, write_outputs

    result = run_sweep(spec, out_dir=args.out, scheduler=args.scheduler, workers=args.workers, progress=not args.quiet)
    print(summary(result))
    for path in write_outputs(result, args.out):
        print(f"wrote {path}")
    return 1 if result.failed else 0
