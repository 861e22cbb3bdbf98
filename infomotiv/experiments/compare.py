"""One sweep in several folders that differ in a setting (physics, say), cut alike.

A sensitivity question ("does the paper's comparison change with plausible
contacts?") compares folders that ran the same grid with one setting changed.
To compare like with like, every run is cut to its first ``batches`` batches and
only the seeds whose runs in every shared cell of every folder reach that length
are kept; the paper's statements (:mod:`.statements`) and the cell tables
(:func:`~.results.cells`) are then computed on each folder's cut runs.

>>> from infomotiv.experiments import compare
>>> c = compare.comparison({"source": recs_a, "fine": recs_b}, batches=600)  # doctest: +SKIP
>>> c.seeds, c.differing                                                    # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from .results import Record, _flatten, _hashable

__all__ = ["Comparison", "ComparisonError", "cut", "comparison"]

#: config keys that never define a cell (they vary inside one)
_NOT_CELL = ("seed", "batches")


class ComparisonError(ValueError):
    """Folders that cannot be compared (no shared cell, no shared seed, bad length)."""


@dataclass(frozen=True)
class Comparison:
    """Folders cut alike.

    records : folder name -> its cut runs (shared cells and seeds only, all complete).
    batches : the length every run was cut to.
    seeds : the seeds kept (sorted).
    differing : folder name -> the flattened config keys whose values differ
        between the folders (the compared setting), with this folder's values.
    left_out : folder name -> runs not kept (other cells, other seeds, too short).
    """

    records: Mapping[str, list[Record]]
    batches: int
    seeds: tuple[int, ...]
    differing: Mapping[str, dict[str, Any]]
    left_out: Mapping[str, int]


def cut(records: Sequence[Record], batches: int) -> list[Record]:
    """Each run's first ``batches`` batches.

    A run with at least that many batches becomes a complete run of exactly
    ``batches`` (its config's ``batches`` says so); a shorter one is returned
    as an incomplete run (complete or not at its own length).
    """
    if isinstance(batches, bool) or not isinstance(batches, int) or batches < 1:
        raise ComparisonError(f"batches must be a positive int, got {batches!r}")
    out = []
    for r in records:
        if len(r.r_ex) < batches:
            out.append(dataclasses.replace(r, complete=False))
            continue
        out.append(dataclasses.replace(
            r, r_ex=r.r_ex[:batches], r_in={k: v[:batches] for k, v in r.r_in.items()},
            batches_done=batches, complete=True, config={**r.config, "batches": batches},
        ))  # fmt: skip
    return out


def _differing(folders: Mapping[str, Sequence[Record]]) -> list[str]:
    """Flattened config keys (less seed, batches) whose value sets differ between folders."""
    values: dict[str, dict[str, set]] = {}
    for name, recs in folders.items():
        for r in recs:
            for k, v in _flatten(r.config).items():
                if k not in _NOT_CELL:
                    values.setdefault(k, {}).setdefault(name, set()).add(_hashable(v))
    keys = []
    for k, per in values.items():
        sets = [frozenset(per.get(n, {None})) for n in folders]
        if len(set(sets)) > 1:
            keys.append(k)
    return sorted(keys)


def comparison(
    folders: Mapping[str, Sequence[Record]], batches: int | None = None,
    max_seeds: int | None = None,
) -> Comparison:  # fmt: skip
    """The runs of ``folders`` (name -> records) cut alike.

    Parameters
    ----------
    folders : at least two folders' records (:func:`~.results.load_records`).
    batches : cut length; default the shortest complete run of any folder.
    max_seeds : keep at most this many of the shared seeds (the lowest).

    Raises
    ------
    ComparisonError : fewer than two folders, no cell or no seed shared by all.
    """
    if len(folders) < 2:
        raise ComparisonError(f"a comparison needs at least two folders, got {list(folders)}")
    if batches is None:
        lengths = [len(r.r_ex) for recs in folders.values() for r in recs if r.complete]
        if not lengths:
            raise ComparisonError("no complete run in the folders to take a length from")
        batches = min(lengths)
    cuts = {name: cut(recs, batches) for name, recs in folders.items()}
    diff = _differing(cuts)

    def cell(r: Record) -> Any:
        flat = _flatten(r.config)
        return _hashable({k: v for k, v in flat.items() if k not in _NOT_CELL and k not in diff})

    cells = None
    for recs in cuts.values():
        these = {cell(r) for r in recs}
        cells = these if cells is None else cells & these
    if not cells:
        raise ComparisonError(f"the folders {list(folders)} share no cell (they differ in "
                              f"more than {diff})")  # fmt: skip
    seeds = None
    for recs in cuts.values():
        for c in cells:
            have = {r.config.get("seed") for r in recs if r.complete and cell(r) == c}
            seeds = have if seeds is None else seeds & have
    if not seeds:
        raise ComparisonError(f"no seed has a complete run of {batches} batches in every "
                              f"shared cell of {list(folders)}")  # fmt: skip
    kept = tuple(sorted(seeds))[: max_seeds if max_seeds is not None else None]
    records, left_out, differing = {}, {}, {}
    for name, recs in cuts.items():
        keep = [r for r in recs if r.complete and cell(r) in cells and r.config.get("seed") in kept]
        records[name] = keep
        left_out[name] = len(recs) - len(keep)
        flat = [_flatten(r.config) for r in keep]
        # one of each value (lists and dicts too: told apart by their hashable form)
        differing[name] = {k: sorted({_hashable(f.get(k)): f.get(k) for f in flat}.values(),
                                     key=repr) for k in diff}  # fmt: skip
        differing[name] = {k: (v[0] if len(v) == 1 else v) for k, v in differing[name].items()}
    # a key that follows the seed (an estimator's pair draw) differs between folders of
    # other seeds; over the kept seeds it is the same everywhere and is no setting
    same = [k for k in diff
            if len({_hashable(d[k]) for d in differing.values()}) == 1]  # fmt: skip
    for d in differing.values():
        for k in same:
            del d[k]
    return Comparison(records=records, batches=batches, seeds=kept, differing=differing,
                      left_out=left_out)  # fmt: skip
