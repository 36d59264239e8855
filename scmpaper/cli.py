"""Command line: ``scmpaper <command> ...``.

Commands
--------
render
    Execute the notebooks and write the offline HTML site (:mod:`scmpaper.render`).
references
    Re-execute the notebooks and refresh their nbval references
    (:mod:`scmpaper.regression`).
reproduce
    Run the paper's examples and write their Pareto sets and fronts to data/
    (:mod:`scmpaper.reproduce`).

Each command is a function ``_cmd_<name>(args) -> int`` registered in :func:`build_parser`;
add a command by adding a subparser there.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence
from pathlib import Path


def _cmd_render(args: argparse.Namespace) -> int:
    from .render import render_site

    t0 = time.perf_counter()
    try:
        pages = render_site(args.notebooks, args.out, only=args.only, timeout=args.timeout,
                            progress=lambda line: print(line, flush=True))
    except ValueError as exc:
        print(f"scmpaper render: {exc}", file=sys.stderr)
        return 2
    failed = [p.name for p in pages if p.error]
    print(f"{len(pages)} notebook(s) in {args.out}/, {time.perf_counter() - t0:.1f} s"
          + (f"; failed: {', '.join(failed)}" if failed else ""))
    return 1 if failed else 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from . import reproduce

    names = args.examples or list(reproduce.FILES)
    unknown = sorted(set(names) - set(reproduce.FILES))
    if unknown:
        print(f"scmpaper reproduce: unknown example(s) {unknown}; choose from "
              f"{list(reproduce.FILES)}", file=sys.stderr)
        return 2
    for name in names:
        print(f"{name}: solving ...", flush=True)
        run = reproduce.sect41(progress=True) if name == "sect41" else \
            reproduce.sect42(progress=True)
        path = reproduce.save(run, Path(args.data) / reproduce.FILES[name])
        print(f"{name}: {run.result.pareto_set.shape[0]} Pareto cells, "
              f"{run.result.n_evaluations} evaluations, {run.seconds:.1f} s -> {path}")
    return 0


def _cmd_references(args: argparse.Namespace) -> int:
    from .regression import build_references

    paths = build_references(args.only, progress=lambda line: print(line, flush=True))
    if not paths:
        print(f"scmpaper references: no notebook matches {args.only!r}", file=sys.stderr)
        return 2
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with one subparser per command."""
    parser = argparse.ArgumentParser(prog="scmpaper", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("render", help="execute the notebooks and write the offline HTML site",
                       description="Execute notebooks/*.py (jupytext percent scripts) and write "
                                   "an offline HTML site with an index page.")
    p.add_argument("--out", default="site", help="site folder (default: site/, git-ignored)")
    p.add_argument("--notebooks", default="notebooks", help="folder of percent scripts")
    p.add_argument("--only", metavar="PATTERN", help="glob on notebook names, e.g. '03*'")
    p.add_argument("--timeout", type=int, default=1800, help="seconds allowed per cell")
    p.set_defaults(func=_cmd_render)

    p = sub.add_parser("reproduce", help="run the paper's examples and save them under data/",
                       description="Solve the Sect. 4.1 and 4.2 problems with SCM on the "
                                   "paper's grids and write data/sect4*_pareto.csv.")
    p.add_argument("examples", nargs="*", metavar="EXAMPLE",
                   help="sect41 and/or sect42 (default: both)")
    p.add_argument("--data", default=str(_data_dir()), help="output folder (default: data/)")
    p.set_defaults(func=_cmd_reproduce)

    p = sub.add_parser("references", help="re-execute notebooks and refresh nbval references",
                       description="Execute notebooks/NN_*.py and write their executed "
                                   "references to notebooks/reference/ (for pytest --nbval).")
    p.add_argument("--only", metavar="PATTERN", help="glob on notebook names, e.g. '03*'")
    p.set_defaults(func=_cmd_references)
    return parser


def _data_dir() -> Path:
    from .reproduce import DATA

    return DATA


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``scmpaper`` console script."""
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
