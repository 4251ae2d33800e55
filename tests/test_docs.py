"""The documentation covers what it promises: every public name in the API reference, every
equation (1)-(42) of the paper on the equation page, every figure of the paper in the gallery.

The pages themselves are built and checked by ``sphinx-build -W`` in CI; these tests read the
sources, so that a new public name or a renamed page fails fast, without Sphinx.
"""

import inspect
import pathlib
import re

import pytest

import ballplate
import ballplate.comparison
import ballplate.explore
import ballplate.fastest
import ballplate.plot
import ballplate.trajectory

# The widget needs the widgets extra (anywidget); without it its page is not checked.
try:
    import ballplate.widgets as widgets
except ImportError:
    widgets = None

ROOT = pathlib.Path(__file__).parent.parent
DOCS, EXAMPLES = ROOT / "docs", ROOT / "examples"
if not (DOCS / "conf.py").exists():
    pytest.skip("the documentation sources are not beside these tests", allow_module_level=True)


def documented_names() -> set[str]:
    """Fully qualified names listed in the API reference's autosummary tables."""
    names, module, in_table = set(), None, False
    for line in (DOCS / "api.rst").read_text().splitlines():
        if line.startswith(".. currentmodule::"):
            module = line.split("::")[1].strip()
        elif line.startswith(".. autosummary::"):
            in_table = True
        elif in_table and line.strip() and not line.startswith(" "):
            in_table = False
        elif in_table and line.strip() and not line.strip().startswith(":"):
            names.add(f"{module}.{line.strip()}")
    return names


def public_names(module) -> set[str]:
    """The module's own public functions and classes and its upper-case constants."""
    if hasattr(module, "__all__"):
        return {f"{module.__name__}.{name}" for name in module.__all__}
    own = set()
    for name, value in vars(module).items():
        if name.startswith("_"):
            continue
        defined_here = (inspect.isfunction(value) or inspect.isclass(value)) and value.__module__ == module.__name__
        # TYPE_CHECKING is typing's flag for imports that only the type checker sees.
        constant = name.isupper() and not inspect.ismodule(value) and name != "TYPE_CHECKING"
        if defined_here or constant:
            own.add(name)
    return {f"{module.__name__}.{name}" for name in own}


MODULES = {
    module.__name__: module
    for module in (
        ballplate,
        ballplate.plot,
        ballplate.trajectory,
        ballplate.fastest,
        ballplate.comparison,
        ballplate.explore,
        widgets,
    )
    if module is not None
}


def resolve(qualified: str):
    module, name = qualified.rsplit(".", 1)
    return getattr(MODULES[module], name)


def test_public_names_have_api_pages():
    documented = documented_names()
    for module in MODULES.values():
        for name in sorted(public_names(module)):
            # A name that ballplate re-exports is documented once, under ballplate.
            top = f"ballplate.{name.rsplit('.', 1)[1]}"
            if name not in documented and not (top in documented and resolve(top) is resolve(name)):
                pytest.fail(f"{name} has no entry in docs/api.rst")


def test_api_pages_name_real_objects():
    for name in sorted(documented_names()):
        if widgets is None and name.startswith("ballplate.widgets."):
            continue  # the widgets extra is not installed
        resolve(name)  # raises AttributeError for a name that is not there


def test_equation_page_covers_every_equation():
    text = (DOCS / "theory.rst").read_text()
    # "\(1)": the backslash keeps reST from reading "(1)" as an enumerated list.
    rows = {int(number) for number in re.findall(r"^\s*\* - \\\((\d+)\)$", text, flags=re.MULTILINE)}
    assert rows == set(range(1, 43)), f"missing rows: {sorted(set(range(1, 43)) - rows)}"


def test_equation_page_names_real_code():
    """Every Rust item and Python name on the equation page exists where the page says it is."""
    text = (DOCS / "theory.rst").read_text()
    cells = re.findall(r"``src/(\w+)\.rs``:((?:\s*``\w+``,?)+)", text)
    assert len(cells) > 30
    for module, items in cells:
        source = (ROOT / "src" / f"{module}.rs").read_text()
        for item in re.findall(r"``(\w+)``", items):
            definition = rf"\b(fn|struct|enum|trait|const|type)\s+{item}\b"
            assert re.search(definition, source), f"src/{module}.rs has no {item}"
    names = re.findall(r":(?:func|class|meth|attr):`~?(ballplate\.[\w.]+)`", text)
    assert len(names) > 30
    for name in names:
        owner, _, attribute = name.rpartition(".")
        value = ballplate
        for part in owner.split(".")[1:]:
            value = getattr(value, part)
        fields = getattr(value, "__dataclass_fields__", {})
        assert hasattr(value, attribute) or attribute in fields, f"{name} does not exist"


@pytest.mark.parametrize("figure", [3, 5, 6, 7, 8, 9, 10])
def test_gallery_has_every_figure_of_the_paper(figure):
    assert list(EXAMPLES.glob(f"paper/plot_fig{figure:02d}_*.py")), f"no gallery script for Fig. {figure}"
