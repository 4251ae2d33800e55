"""Sphinx configuration of ballplate's documentation.

Build with ``sphinx-build -W --keep-going docs docs/_build/html`` after ``pip install ".[docs]"``.
The gallery's scripts (``examples/**/plot_*.py``) run at build time: their figures are the real output.
"""

import sys
from pathlib import Path

import ballplate

DOCS = Path(__file__).parent
sys.path.insert(0, str(DOCS / "_ext"))  # gallery_scrapers: the animation's GIF

project = "ballplate"
author = "the ballplate developers"
copyright = "the ballplate developers"
release = version = ballplate.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_parser",  # the README's performance section, included as it stands
    "sphinx_gallery.gen_gallery",
]

exclude_patterns = ["_build", "figures", "**/*.ipynb", "**/*.py", "**/*.zip", "**/*.md5"]
templates_path = ["_templates"]
default_role = "code"

# API pages from the docstrings (numpydoc sections); one page per public name.
autosummary_generate = True
autodoc_default_options = {"members": False}
autodoc_typehints = "none"  # the numpydoc sections give the types
numpydoc_show_class_members = False  # the class template lists the methods instead
numpydoc_class_members_toctree = False
numpydoc_attributes_as_param_list = True
# Every documented object: a docstring, its parameters documented and no unknown ones, a Returns
# section where it returns something.
numpydoc_validation_checks = {"GL08", "PR01", "PR02", "RT01"}
# Results, made by the library and not by users: their fields are documented as Attributes.
numpydoc_validation_exclude = {
    r"^ballplate\.(Plan|Simulation|StepMap|ContactState|Samples|Continuity|CompositePlan|Geodesic|PlanBatch|ReachableSet|Execution|MonteCarlo|Actuation|ActuationSamples|ActuationLimit|DynamicSimulation|DynamicError|Comparison|ComparisonRow|fastest\.FastestProfile)$"
}
source_suffix = {".rst": "restructuredtext"}

sphinx_gallery_conf = {
    "examples_dirs": "../examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",  # run every plot_*.py (all of the gallery's scripts)
    "image_scrapers": ("matplotlib", "gallery_scrapers.gif_scraper"),
    "subsection_order": ["../examples/paper", "../examples/usage", "../examples/beyond"],
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "backreferences_dir": None,
    "show_memory": False,
    "capture_repr": (),  # print() shows what a script computes; the axes it returns are drawn
}

html_theme = "pydata_sphinx_theme"
html_title = "ballplate"
html_theme_options = {
    "navigation_with_keys": False,
    "navbar_persistent": ["search-button"],
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
    "footer_start": ["copyright"],
    "footer_end": ["sphinx-version", "theme-version"],
}
html_show_sourcelink = False
# Pages without sub-pages need no section navigation; the equation tables get the width.
html_sidebars = {page: [] for page in ("index", "install", "theory", "performance")}
