"""The paper's statements, tested on a results folder (read-only).

A thin wrapper: the statements are package data
(``infomotiv/experiments/paper/statements/*.toml``) and their tests library
code (:mod:`infomotiv.experiments.statements`); ``infomotiv report DIR`` puts
the same sections on its page. This prints (or writes) the sections of every
shipped statements file that applies to DIR's runs.

Run:  python benchmarks/paper_statements.py /work/runs/cartpole-B-wrapped --out docs/x.md
"""

from __future__ import annotations

import argparse
from pathlib import Path

from infomotiv._io import write_text
from infomotiv.experiments.report import statements_sections
from infomotiv.experiments.results import tables


def report(directory: Path) -> str:
    """The Markdown sections of the statements and the IRF alignment of ``directory``."""
    _, cells, records = tables(directory)
    parts, _, _ = statements_sections(records, cells, where=str(directory))
    if not parts:
        return f"no shipped statement applies to the runs in {directory}\n"
    return "\n\n".join(parts) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("directory", type=Path)
    ap.add_argument("--out", type=Path, default=None, help="markdown file (default: stdout)")
    args = ap.parse_args()
    text = report(args.directory)
    if args.out is None:
        print(text)
    else:
        write_text(args.out, text)
        print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
