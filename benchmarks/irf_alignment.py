"""Does the IRF reward what the task rewards? R_in against R_ex over the gamma = 0 runs.

A thin wrapper over :mod:`infomotiv.experiments.alignment` (its docstring says
what is measured); ``infomotiv report DIR`` puts the same table on its page.

Run:  python benchmarks/irf_alignment.py /work/runs/cartpole-B-wrapped
"""

from __future__ import annotations

import argparse
from pathlib import Path

from infomotiv.experiments.alignment import alignment, table
from infomotiv.experiments.results import load_records


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("directory", type=Path)
    ap.add_argument("--threshold", type=float, default=1000.0)
    ap.add_argument("--low", type=float, default=10.0)
    args = ap.parse_args()
    records = load_records(args.directory, complete_only=True)
    print(table(alignment(records, args.threshold, args.low)))


if __name__ == "__main__":
    main()
