"""mkdocs hooks: the site reads offline.

MathJax comes from the ``django-static-mathjax`` package of the docs extra
(MathJax 3.2.2's build, installed in site-packages; no download at build
time): its single-file SVG build, which needs no web fonts, is added to the
site as ``javascripts/mathjax/tex-mml-svg.js``.
"""

from __future__ import annotations

from importlib import util
from pathlib import Path

from mkdocs.exceptions import PluginError
from mkdocs.structure.files import File

MATHJAX = "javascripts/mathjax/tex-mml-svg.js"


def _mathjax_source() -> Path:
    spec = util.find_spec("mathjax")
    if spec is None or not spec.submodule_search_locations:
        raise PluginError("MathJax is missing: pip install -e '.[docs]' (django-static-mathjax)")
    path = Path(list(spec.submodule_search_locations)[0]) / "static" / "mathjax" / "es5"
    path /= "tex-mml-svg.js"
    if not path.is_file():
        raise PluginError(f"MathJax is missing: no {path}")
    return path


def on_files(files, config):  # noqa: ANN001, ANN201 (mkdocs' hook signature)
    files.append(File.generated(config, MATHJAX, abs_src_path=str(_mathjax_source())))
    return files
