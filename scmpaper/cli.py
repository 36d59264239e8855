"""Command line: ``scmpaper <command> ...``.

Commands
--------
render
    Execute the notebooks and write the offline HTML site (:mod:`scmpaper.render`).

Each command is a function ``_cmd_<name>(args) -> int`` registered in :func:`build_parser`;
add a command by adding a subparser there.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Sequence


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
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``scmpaper`` console script."""
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
