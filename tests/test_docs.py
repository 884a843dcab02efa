"""The documents that are generated stay what their generator writes now, and the README
keeps the two set-up commands CI runs."""
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _generator():
    spec = importlib.util.spec_from_file_location("docs_generate", ROOT / "docs" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_cases_page_is_in_sync_with_the_schema():
    """docs/cases.md is `cases --describe` of every built-in case: regenerate it with
    `python docs/generate.py cases` after changing a case."""
    assert (ROOT / "docs" / "cases.md").read_text() == _generator().cases_markdown() + "\n"


def test_readme_starts_with_the_install_and_test_commands():
    lines = (ROOT / "README.md").read_text().splitlines()
    block = lines[lines.index("```") + 1:][:2]
    assert block[0].startswith("pip install . && hybrid-uwx run")
    assert block[1].startswith('pip install ".[test,mpi]" && python -m pytest -q')
    assert len(lines) <= 80


# names of the team's notes beside the checkout, which users do not have (spelled in
# parts so that this file does not name them itself)
OUTSIDE = ("physics" + ".md", ".." + "/shared")


def test_documents_point_only_inside_the_repository():
    for path in [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md")):
        text = path.read_text()
        assert not any(name in text for name in OUTSIDE), path
