"""The documentation cannot rot: the site builds in strict mode, and every
fenced code block of the README and docs/*.md runs (see docs/docs-tests.md).

Blocks run in a fresh, empty temporary directory per page, in page order (a
block reads only what an earlier block of its page wrote). Markers
on the lines before a block (HTML comments, visible in the Markdown source):

* ``<!-- skip-test: reason -->``: not run (installs packages, runs for minutes);
  the README's ``<!-- main-command -->`` and ``<!-- test-command -->`` too;
* ``<!-- doctest-replace: OLD => NEW -->``: run with OLD replaced by NEW (a
  reduced scale); OLD must occur in the block, and NEW may differ from it only
  in numbers no larger than OLD's (test_replacements_only_scale_down).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass
from html import unescape
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE_README = ROOT / "examples" / "infomotiv-example-plugin" / "README.md"
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), EXAMPLE_README]

RUN = {"python": "python", "py": "python", "bash": "bash", "sh": "bash", "shell": "bash"}
SHOW = {"text", "toml", "json", "yaml", "ini", "cfg", "csv", "output", "markdown", "html",
        "latex", "diff"}  # fmt: skip
SKIP_MARKERS = ("main-command", "test-command")

_FENCE = re.compile(r"^(?P<indent>[ \t]*)(?P<fence>`{3,}|~{3,})[ \t]*(?P<lang>[^\s`{]*)")
_COMMENT = re.compile(r"^\s*<!--\s*(?P<body>.*?)\s*-->\s*$")


@dataclass
class Block:
    page: Path
    line: int  # 1-based line of the opening fence
    lang: str
    code: str
    skip: str | None
    replace: list[tuple[str, str]]

    @property
    def id(self) -> str:
        return f"{self.page.relative_to(ROOT)}:{self.line}"


def collect(page: Path) -> list[Block]:
    """The fenced blocks of ``page`` with the markers on the lines before each."""
    lines = page.read_text(encoding="utf-8").splitlines()
    blocks: list[Block] = []
    i = 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, lang = m["indent"], m["fence"], m["lang"].lower()
        body: list[str] = []
        j = i + 1
        while j < len(lines) and not (
            lines[j].strip().startswith(fence) and lines[j].strip().strip(fence[0]) == ""
        ):
            body.append(lines[j][len(indent) :] if lines[j].startswith(indent) else lines[j])
            j += 1
        skip, replace = None, []
        k = i - 1
        while k >= 0 and (_COMMENT.match(lines[k]) or not lines[k].strip()):
            c = _COMMENT.match(lines[k])
            if c:
                text = c["body"]
                if text.startswith("skip-test:"):
                    skip = text.partition(":")[2].strip() or "marked skip-test"
                elif text in SKIP_MARKERS:
                    skip = f"the README's {text}: CI runs it itself"
                elif text.startswith("doctest-replace:"):
                    old, sep, new = text.partition(":")[2].partition("=>")
                    if not sep:
                        raise ValueError(f"{page}:{k + 1}: doctest-replace needs OLD => NEW")
                    replace.append((old.strip(), new.strip()))
            k -= 1
        blocks.append(Block(page, i + 1, lang, "\n".join(body) + "\n", skip, replace))
        i = j + 1
    return blocks


ALL = [b for p in PAGES if p.exists() for b in collect(p)]


def test_every_block_says_what_it_is():
    bad = [f"{b.id} ({b.lang or 'no language'})" for b in ALL
           if b.lang not in RUN and b.lang not in SHOW]  # fmt: skip
    assert not bad, (
        "tag these blocks with a language that runs (python, bash) or one that only "
        f"shows ({', '.join(sorted(SHOW))}): " + "; ".join(bad)
    )


def test_the_collector_reads_markers(tmp_path):
    page = tmp_path / "p.md"
    page.write_text(
        "<!-- skip-test: too slow -->\n```bash\nsleep 600\n```\n\n"
        "<!-- doctest-replace: 1000 => 10 -->\n<!-- doctest-replace: a => b -->\n"
        "```python\nprint(1000, 'a')\n```\n- item\n\n  ```text\n  shown\n  ```\n"
    )
    one, two, three = collect(page)
    assert (one.skip, one.code) == ("too slow", "sleep 600\n")
    assert two.skip is None and two.replace == [("a", "b"), ("1000", "10")]
    assert (three.lang, three.code, three.line) == ("text", "shown\n", 13)


_NUMBER = re.compile(r"\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")


def scaled_down(old: str, new: str) -> bool:
    """Whether ``new`` is ``old`` with numbers replaced by numbers no larger."""
    if _NUMBER.sub("#", old) != _NUMBER.sub("#", new):
        return False
    return all(
        float(b) <= float(a)
        for a, b in zip(_NUMBER.findall(old), _NUMBER.findall(new), strict=True)
    )


def test_replacements_only_scale_down():
    assert scaled_down("--batches 2000", "--batches 20")
    assert scaled_down("seed=range(8)", "seed=range(2)")
    assert not scaled_down("--batches 50", "--batches 1 --task-param horizon=50")
    assert not scaled_down("--batches 20", "--batches 200")
    assert not scaled_down("infomotiv reproduce", "infomotiv reproduce --out results/B")
    bad = [f"{b.id}: {old!r} => {new!r}" for b in ALL for old, new in b.replace
           if not scaled_down(old, new)]  # fmt: skip
    assert not bad, (
        "doctest-replace may only scale numbers down (what runs is what a reader "
        "types): " + "; ".join(bad)
    )


def _command(page: Path, lead: str) -> list[str]:
    return [b.code for b in collect(page) if b.lang == "bash" and b.code.startswith(lead)]


def test_the_quickstart_shows_the_readmes_two_commands():
    readme = {b.skip: b.code for b in collect(ROOT / "README.md") if b.skip}
    main = readme["the README's main-command: CI runs it itself"]
    test = readme["the README's test-command: CI runs it itself"]
    assert "infomotiv reproduce" in main and "python -m pytest" in test
    quick = _command(ROOT / "docs" / "quickstart.md", "python3 -m venv")
    assert quick == [main, test]


@pytest.fixture(scope="session")
def namespaces():
    """One namespace per page: its python blocks build on each other, as in a notebook."""
    made: dict[Path, dict] = {}
    return lambda page: made.setdefault(page, {"__name__": "__docs__"})


@pytest.fixture(scope="session")
def page_dirs(tmp_path_factory):
    """One empty working directory per page: the files a block reads, an earlier
    block of the same page wrote (as a reader following the page would)."""
    made: dict[Path, Path] = {}

    def get(page: Path) -> Path:
        if page not in made:
            made[page] = tmp_path_factory.mktemp(page.stem)
        return made[page]

    return get


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["MPLBACKEND"] = "Agg"
    return env


@pytest.mark.parametrize(
    "block", [b for b in ALL if b.lang in RUN], ids=lambda b: f"{b.id}-{b.lang}"
)
def test_code_block_runs(block, page_dirs, namespaces, monkeypatch):
    if block.skip:
        pytest.skip(block.skip)
    if block.page == EXAMPLE_README and not _installed("infomotiv-example-plugin"):
        pytest.skip("the example plugin is not installed")
    code = block.code
    for old, new in block.replace:
        assert old in code, f"{block.id}: doctest-replace {old!r} does not occur in the block"
        code = code.replace(old, new)
    cwd = page_dirs(block.page)
    if RUN[block.lang] == "python":
        monkeypatch.chdir(cwd)
        monkeypatch.setenv("MPLBACKEND", "Agg")
        exec(compile(code, block.id, "exec"), namespaces(block.page))
    else:
        res = subprocess.run(["bash", "-euo", "pipefail", "-c", code], cwd=cwd, env=_env(),
                             capture_output=True, text=True, timeout=600)  # fmt: skip
        assert res.returncode == 0, f"{block.id} failed:\n{res.stdout}\n{res.stderr}"


def _installed(dist: str) -> bool:
    from importlib import metadata

    try:
        metadata.distribution(dist)
    except metadata.PackageNotFoundError:
        return False
    return True


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The site, built once with ``mkdocs build --strict`` (warnings are errors)."""
    pytest.importorskip("mkdocs", reason="mkdocs is in the docs extra")
    pytest.importorskip("mkdocstrings", reason="mkdocstrings is in the docs extra")
    out = tmp_path_factory.mktemp("site") / "site"
    res = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-q", "-d", str(out)],
        cwd=ROOT, env={**_env(), "NO_MKDOCS_2_WARNING": "1"}, capture_output=True, text=True,
        timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stdout + res.stderr
    return out


def test_mkdocs_builds_in_strict_mode(site):
    cli = (site / "cli.html").read_text()
    for command in ("estimate", "run", "sweep", "plot", "render", "plugins"):
        assert f"infomotiv {command}" in cli, f"the CLI reference lacks {command}"
    api = (site / "api.html").read_text()
    assert "check_estimator" in api and "predictive_information" in api


class _Refs(HTMLParser):
    """(tag, attribute, value, rel) of every URL an HTML page references."""

    def __init__(self) -> None:
        super().__init__()
        self.refs: list[tuple[str, str, str, str]] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        for name in ("href", "src"):
            if a.get(name) is not None:
                self.refs.append((tag, name, a[name], a.get("rel") or ""))


def _refs(page: Path) -> list[tuple[str, str, str, str]]:
    parser = _Refs()
    parser.feed(page.read_text(encoding="utf-8"))
    return parser.refs


def test_the_site_reads_offline(site):
    """Opened from file://: no script or stylesheet from the network, and every
    internal link (pages, images, scripts, styles) is a file of the site (a
    folder would open a directory listing)."""
    # 404.html is a web server's page for any missing URL (root-relative links);
    # the file system never shows it
    pages = sorted(p for p in site.rglob("*.html") if p.name != "404.html")
    assert len(pages) > 20
    remote, broken = [], []
    for page in pages:
        for tag, attr, url, rel in _refs(page):
            where = f"{page.relative_to(site)}: <{tag} {attr}={url!r}>"
            parts = urlsplit(url)
            if parts.scheme or url.startswith("//"):
                if (tag == "script" or "stylesheet" in rel or tag == "link") and (
                    parts.scheme in ("http", "https") or url.startswith("//")
                ):
                    remote.append(where)
                continue
            if not parts.path:  # a fragment of the page itself
                continue
            target = (page.parent / unquote(parts.path)).resolve()
            if not target.is_file():
                broken.append(where)
    assert not remote, "loaded from the network: " + "; ".join(remote[:10])
    assert not broken, f"{len(broken)} internal links to no file: " + "; ".join(broken[:10])


def test_math_is_rendered_by_the_bundled_mathjax(site):
    mathjax = site / "javascripts" / "mathjax" / "tex-mml-svg.js"
    assert mathjax.is_file() and b"MathJax" in mathjax.read_bytes()[:200_000]
    concepts = (site / "concepts.html").read_text()
    assert 'class="arithmatex"' in concepts
    assert "javascripts/mathjax/tex-mml-svg.js" in concepts


def _words(text: str) -> str:
    """``text`` with runs of white space and Markdown's emphasis marks as one space."""
    return re.sub(r"[\s_*`]+", " ", text).strip()


def _page_text(html: str) -> str:
    return _words(unescape(re.sub(r"<[^>]+>", " ", html)))


def test_the_cli_reference_shows_whole_help_texts(site):
    import click

    from infomotiv.cli import main

    html = (site / "cli.html").read_text()
    page = _page_text(html)
    items = {_page_text(li).replace(" :", ":")
             for li in re.findall(r"<li>(.*?)</li>", html, flags=re.S)}  # fmt: skip
    for name, command in main.commands.items():
        ctx = click.Context(command, info_name=name)
        helptext = _words(command.help or "")
        assert helptext and helptext in page, f"infomotiv {name}: help text not whole"
        first = (command.help or "").strip().splitlines()[0]
        if _words(first) != helptext:  # a list of the help's first lines cuts sentences
            assert f"{name}: {_words(first)}" not in items, f"infomotiv {name}: cut {first!r}"
        for param in command.get_params(ctx):
            record = param.get_help_record(ctx)
            if record is not None:
                assert _words(record[1]) in page, f"infomotiv {name} {record[0]}: help cut"
