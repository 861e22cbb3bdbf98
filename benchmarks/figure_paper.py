"""A results folder as the docs' figure and cell table (read-only on the folder).

A thin wrapper over :func:`infomotiv.experiments.report.cells_section` (the
"Cell table and figure" part of ``infomotiv report``): draws the paper-layout
learning curves of every complete run in DIR to ``--out``, optionally the
batches-to-threshold figure to ``--thresholds-out``, and prints (or writes to
``--table``) the markdown section: the scale, the cell table and what each
column means. Nothing is written into DIR.

Run:  python benchmarks/figure_paper.py /work/runs/cartpole-B-wrapped \\
          --out docs/img/cartpole_B_wrapped_full.png --table docs/cartpole_B_wrapped_full.md
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from infomotiv._io import write_text
from infomotiv.experiments.report import cells_section
from infomotiv.experiments.results import tables


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("directory", type=Path)
    ap.add_argument("--out", type=Path, required=True, help="PNG of the learning curves")
    ap.add_argument("--thresholds-out", type=Path, default=None, help="PNG of batches-to-threshold")
    ap.add_argument("--table", type=Path, default=None, help="markdown file (default: stdout)")
    ap.add_argument("--threshold", type=float, action="append", default=None)
    ap.add_argument("--smooth", type=int, default=100, help="curve smoothing (batches)")
    args = ap.parse_args()

    t0 = time.perf_counter()
    got = tables(args.directory, thresholds=args.threshold)
    text = cells_section(args.directory, args.out, out_dir=(args.table or Path("x")).parent,
                         smooth=args.smooth, thresholds_png=args.thresholds_out,
                         tables_=got)  # fmt: skip
    if args.table is not None:
        write_text(args.table, text)
        print(f"wrote {args.table}")
    else:
        print(text)
    print(f"figure: {args.out} ({time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
