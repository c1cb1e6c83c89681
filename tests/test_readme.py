"""The README's Python examples run as written, in order (later blocks may use the names
earlier ones defined, as a reader's session would); so do those of the pages under
``docs/`` that the README links to (the longer examples moved there)."""

import re
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = sorted((ROOT / "docs").glob("*.md"))


def _run_blocks(page: Path) -> None:
    blocks = re.findall(r"```python\n(.*?)```", page.read_text(encoding="utf-8"), flags=re.DOTALL)
    assert blocks, f"{page.name} has no Python example"
    namespace: dict = {}
    for k, code in enumerate(blocks):
        exec(compile(code, f"{page.name} python block {k}", "exec"), namespace)  # noqa: S102 - the point of the test


def test_readme_examples_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _run_blocks(README)


@pytest.mark.parametrize("page", [p for p in PAGES if "```python" in p.read_text(encoding="utf-8")], ids=lambda p: p.name)
def test_docs_page_examples_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    _run_blocks(page)


def test_readme_links_and_figures_exist():
    text = README.read_text(encoding="utf-8")
    targets = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    assert targets
    missing = [t for t in targets if not t.startswith("http") and not (ROOT / t).exists()]
    assert not missing, f"README links to missing files: {missing}"
    assert "docs/solvers.md" in targets and "docs/benchmarks.md" in targets
    for page, anchor in re.findall(r"\]\(([^)#\s]+\.md)#([^)]+)\)", text):  # GitHub's and MyST's heading slugs
        headings = re.findall(r"^#+ (.+)$", (ROOT / page).read_text(encoding="utf-8"), flags=re.MULTILINE)
        slugs = {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-") for h in headings}
        assert anchor in slugs, f"README links to {page}#{anchor}, which has no such heading"


def test_readme_states_python_licence_and_citation():
    text = README.read_text(encoding="utf-8")
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    minimum = project["requires-python"].removeprefix(">=")
    assert f"Python {minimum} or newer" in text
    assert project["license"] == "BSD-3-Clause" and "BSD-3-Clause (`LICENSE`)" in text
    assert (ROOT / "LICENSE").read_text(encoding="utf-8").startswith("BSD 3-Clause License")
    citation = (ROOT / "CITATION.cff").read_text(encoding="utf-8")
    assert "`CITATION.cff`" in text and f"version: {project['version']}" in citation and "license: BSD-3-Clause" in citation
    ci_command = (ROOT / ".ci" / "run").read_text(encoding="utf-8").rstrip().splitlines()[-1]
    assert ci_command.endswith("&& pytest") and f"```bash\n{ci_command}\n```" in text  # .ci/run runs the README's command
    assert "```bash\npip install . && geodesia demo\n```" in text
