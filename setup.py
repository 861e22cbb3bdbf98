"""Build hook (the project is configured in pyproject.toml): a wheel built from a
git checkout (``pip install .``) carries ``infomotiv/_build.json`` with the
checkout's commit and dirty flag, which every run record states in its
provenance (infomotiv.experiments.provenance). An editable install reads the
checkout itself; a build outside git has no stamp."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent


def _git(*args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True,
                             timeout=30)  # fmt: skip
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout if out.returncode == 0 else None


class BuildPyWithCommit(build_py):
    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False) or not (ROOT / ".git").exists():
            return
        commit = _git("rev-parse", "HEAD")
        status = _git("status", "--porcelain", "--untracked-files=no")
        if commit and status is not None:
            target = Path(self.build_lib) / "infomotiv" / "_build.json"
            target.parent.mkdir(parents=True, exist_ok=True)
            stamp = {"commit": commit.strip(), "dirty": bool(status.strip())}
            target.write_text(json.dumps(stamp) + "\n")


setup(cmdclass={"build_py": BuildPyWithCommit})
