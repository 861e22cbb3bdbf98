"""numba's kernel cache lives outside the package, keyed by version and the
source of the numba modules (infomotiv._cache): pip removes the package
without leaving cache files behind, and changed source never runs stale
kernels (issue 23, point 1)."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import infomotiv
from infomotiv._cache import configure, numba_cache_dir, numba_source_hash

ROOT = Path(__file__).resolve().parents[1]


def _env(cache: Path, **extra: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["INFOMOTIV_CACHE_DIR"] = str(cache)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    env.update(extra)
    return env


def _py(code: str, cwd: Path, env: dict[str, str]) -> str:
    res = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True,
                         text=True, timeout=120)  # fmt: skip
    assert res.returncode == 0, res.stderr
    return res.stdout.strip()


def test_the_hash_follows_numba_modules_only(tmp_path):
    (tmp_path / "sub").mkdir()
    kern = tmp_path / "sub" / "_kernels.py"
    kern.write_text("from numba import njit\nX = 1\n")
    other = tmp_path / "cli.py"
    other.write_text("print('no kernels here')\n")
    h0 = numba_source_hash(tmp_path)
    other.write_text("print('still no kernels')\n")
    assert numba_source_hash(tmp_path) == h0  # an edit of the CLI recompiles nothing
    st = kern.stat()
    kern.write_text("from numba import njit\nX = 2\n")  # same size ...
    os.utime(kern, ns=(st.st_atime_ns, st.st_mtime_ns))  # ... and mtime
    h1 = numba_source_hash(tmp_path)
    assert h1 != h0
    want = tmp_path / "c" / "numba" / f"9.9-{h1}"
    assert numba_cache_dir(tmp_path, "9.9", tmp_path / "c") == want


def test_import_points_numba_outside_the_package(tmp_path):
    code = "import infomotiv, numba, os; print(numba.config.CACHE_DIR)"
    got = Path(_py(code, tmp_path, _env(tmp_path / "cache")))
    want = numba_cache_dir(Path(infomotiv.__file__).parent, infomotiv.__version__,
                           tmp_path / "cache")  # fmt: skip
    assert got == want and got.is_dir()
    # numba imported first: its config is set all the same
    code = "import numba, infomotiv; print(numba.config.CACHE_DIR)"
    assert Path(_py(code, tmp_path, _env(tmp_path / "cache"))) == want
    # the user's own NUMBA_CACHE_DIR is left alone
    mine = tmp_path / "mine"
    code = "import infomotiv, numba; print(numba.config.CACHE_DIR)"
    assert _py(code, tmp_path, _env(tmp_path / "cache", NUMBA_CACHE_DIR=str(mine))) == str(mine)


def test_configure_tolerates_an_unwritable_root(tmp_path, monkeypatch):
    blocker = tmp_path / "file"
    blocker.write_text("")
    monkeypatch.setenv("INFOMOTIV_CACHE_DIR", str(blocker))  # a file: no folder below it
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    assert configure(ROOT / "infomotiv", "0") is None
    assert "NUMBA_CACHE_DIR" not in os.environ


def _package(where: Path, value: int) -> None:
    pkg = where / "stalepkg"
    pkg.mkdir(exist_ok=True)
    (pkg / "__init__.py").write_text(
        "from infomotiv._cache import configure\nconfigure(__path__[0], '0')\n"
    )
    (pkg / "a.py").write_text(textwrap.dedent("""\
        from numba import njit
        from .b import g

        @njit(cache=True)
        def f():
            return g()
        """))  # fmt: skip
    (pkg / "b.py").write_text(f"from numba import njit\n\n@njit(cache=True)\ndef g():\n"
                              f"    return {value}\n")  # fmt: skip


def test_a_changed_callee_in_another_file_is_not_run_stale(tmp_path):
    # numba's own check looks only at a.py (unchanged), so with numba's default
    # locator the second run returns 1, from a.f's stale cached machine code;
    # the folder keyed by the sources of both files recompiles it
    env = _env(tmp_path / "cache")
    code = "from stalepkg.a import f; print(f())"
    _package(tmp_path, 1)
    assert _py(code, tmp_path, env) == "1"
    assert _py(code, tmp_path, env) == "1"  # loaded from the cache
    assert list((tmp_path / "cache" / "numba").rglob("*.nbi"))
    assert not list((tmp_path / "stalepkg").rglob("*.nb[ic]"))  # nothing inside the package
    _package(tmp_path, 2)  # a reinstall of changed source
    assert _py(code, tmp_path, env) == "2"
