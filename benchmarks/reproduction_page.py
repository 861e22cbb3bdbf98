"""docs/reproduction.md from the full-scale results folders (read-only on them).

A thin wrapper over ``infomotiv report`` (:mod:`infomotiv.experiments.report`):
every folder ``benchmarks/reproduction_readings.toml`` names that exists under
``--runs`` is reported, with the readings file's hand-written parts (titles,
commands, readings, summary). The same page from the command line::

    infomotiv report --under RUNS --readings benchmarks/reproduction_readings.toml \\
        --out docs/reproduction.md

Run:  python benchmarks/reproduction_page.py --runs /work/runs --out docs/reproduction.md
"""

from __future__ import annotations

import argparse
from pathlib import Path

from infomotiv.experiments.report import load_readings, write_report

READINGS = Path(__file__).with_name("reproduction_readings.toml")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=Path, required=True, help="folder holding the sweep folders")
    ap.add_argument("--out", type=Path, default=Path("docs/reproduction.md"))
    ap.add_argument("--img", type=Path, default=None, help="where the PNGs go (default OUT/../img)")
    ap.add_argument("--readings", type=Path, default=READINGS)
    args = ap.parse_args()
    readings = load_readings(args.readings)
    folders = [args.runs / name for name in readings.folders if (args.runs / name).is_dir()]
    write_report(folders, args.out, readings=readings, img=args.img)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
