"""The documentation: every parameter described, the generated option references up to date, the
README short, no page speaking of issues a reader cannot see, and every relative link leading to a file."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README, ROOT / "benchmarks" / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def load_options():
    """docs/options.py, the generator of the option references (docs/ is not a package)."""
    spec = importlib.util.spec_from_file_location("astrobaby_docs_options", ROOT / "docs" / "options.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


options = load_options()


@pytest.mark.parametrize("model", sorted(options.models()))
def test_every_parameter_has_a_description(model):
    cls = options.models()[model]
    missing = [name for name, f in cls.model_fields.items() if not (f.description or "").strip()]
    assert not missing, f"{cls.__module__}.{model}: no description for {missing}"


def test_the_generator_finds_the_learner_and_robot_models():
    assert {"LearnerParams", "ActionParams", "RobotParams", "SensorParams"} <= set(options.models())


@pytest.mark.parametrize("page", options.DOCS, ids=lambda p: p.name)
def test_the_option_reference_is_what_the_generator_writes_now(page):
    text = page.read_text(encoding="utf-8")
    blocks = options.BLOCK.findall(text)
    assert blocks, f"{page}: no <!-- options: ... --> block"
    assert options.render(text) == text, f"{page} is out of date: run python docs/options.py"


def test_every_documented_model_has_its_table():
    named = {m.group(2) for page in options.DOCS for m in options.BLOCK.finditer(page.read_text(encoding="utf-8"))}
    assert named == set(options.models()), set(options.models()) ^ named


def test_a_table_lists_every_field_with_type_default_and_description():
    from astrobaby.controller.parameters import LearnerParams

    rows = options.table(LearnerParams).splitlines()[2:]
    assert [r.split("|")[1].strip().strip("`") for r in rows] == list(LearnerParams.model_fields)
    percept = next(r for r in rows if r.startswith("| `percept_size` "))
    assert "| int > 0 | required |" in percept
    group = next(r for r in rows if r.startswith("| `decomposition` "))
    assert "| DecompositionParams | `{}` |" in group
    from astrobaby.controller.parameters import DecompositionParams

    others = next(r for r in options.table(DecompositionParams).splitlines() if r.startswith("| `others` "))
    assert '| "random" or "quiet" or "mid" | `mid` |' in others


def test_render_refuses_a_block_for_an_unknown_model():
    with pytest.raises(KeyError, match="NoSuchParams"):
        options.render("<!-- options: NoSuchParams -->\n<!-- /options -->")


def test_the_readme_is_at_most_200_lines():
    lines = README.read_text(encoding="utf-8").count("\n")
    assert lines <= 200, f"README.md has {lines} lines"


def test_no_page_speaks_of_the_issue():
    files = [README, ROOT / "benchmarks" / "README.md", *(p for p in (ROOT / "docs").rglob("*") if p.is_file())]
    said = [
        str(p.relative_to(ROOT))
        for p in files
        if p.suffix in (".md", ".py", ".csv") and "the issue" in p.read_text(encoding="utf-8").lower()
    ]
    assert not said, f"'the issue' in {said}: a reader cannot see issues"


def relative_links(page: Path) -> list[str]:
    text = re.sub(r"```.*?```", "", page.read_text(encoding="utf-8"), flags=re.S)  # not inside code blocks
    return [t for t in LINK.findall(text) if not re.match(r"^[a-z][a-z0-9+.-]*:|^#", t)]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_points_to_an_existing_file(page):
    broken = [t for t in relative_links(page) if not (page.parent / t.split("#")[0]).exists()]
    assert not broken, f"{page.relative_to(ROOT)}: links to missing files: {broken}"


def test_the_link_check_sees_links_and_images(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("[a](x.md) ![b](fig/y.png) [web](https://example.org) [here](#top)\n```\n[not](a/link.md)\n```\n")
    assert relative_links(page) == ["x.md", "fig/y.png"]
