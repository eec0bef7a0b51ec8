"""Sphinx configuration of the flapdyn documentation site.

Build (from the repository root, after ``pip install ".[docs]"``)::

    python -m sphinx -W --keep-going -b html docs docs/_build/html

The user guide is the Markdown pages of docs/ (MyST), the API reference is made from the numpydoc
docstrings (autodoc + numpydoc), and the gallery (docs/gallery/plot_*.py) is executed at every
build by sphinx-gallery, so its numbers and figures are always those of the installed flapdyn.
"""

import os
import re
import sys
from pathlib import Path

import flapdyn

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS))          # docs/flyer_fields.py and docs/examples/ for literalinclude

project = "flapdyn"
author = "the flapdyn developers"
copyright = "2026, the flapdyn developers"
release = version = flapdyn.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.mathjax",
    "sphinx.ext.viewcode",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "_*.md", "examples", "figures/*.py", "gallery/GALLERY_HEADER.rst",
                    "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip",
                    "auto_examples/*.json"]

# MyST: the user guide's Markdown as written (GitHub-flavoured tables, `$...$` left alone)
myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3
suppress_warnings = ["myst.xref_missing"] if os.environ.get("FLAPDYN_DOCS_LENIENT") else []

# API reference: autodoc + numpydoc; members in source order, no class-member autosummary stubs
autodoc_member_order = "bysource"
autodoc_typehints = "none"
autodoc_default_options = {"members": True, "undoc-members": False, "show-inheritance": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False

# the executed gallery
sphinx_gallery_conf = {
    "examples_dirs": "gallery",
    "gallery_dirs": "auto_examples",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "matplotlib_animations": False,
    "within_subsection_order": "FileNameSortKey",    # plot_<n>_...: the reading order
    "write_computation_times": False,      # that page loads jQuery from a CDN: the site stays offline
    "show_memory": False,
    "show_signature": False,
}

html_theme = "pydata_sphinx_theme"
html_title = f"flapdyn {release}"
html_theme_options = {
    "navigation_with_keys": False,
    "header_links_before_dropdown": 4,
    "show_toc_level": 2,
    "secondary_sidebar_items": ["page-toc"],
}
html_static_path = []
html_context = {"default_mode": "light"}   # pydata theme: an empty mode logs a console error on first visit
html_last_updated_fmt = None


def _skip_exported(app, what, name, obj, skip, options):
    """On the module pages, leave out what the ``flapdyn`` page already documents under its
    public name (the same object twice would split its cross-references)."""
    if what == "module" and name in flapdyn.__all__ and getattr(flapdyn, name) is obj:
        return True
    return None


CODE_SPAN = re.compile(r"(``.*?``|`[^`]*`)")


def _escape_bars(line: str) -> str:
    """Escape every | outside code spans (``...``, `...`) of one docstring line."""
    if line.lstrip().startswith(("| ", "+-", "+=")):   # an RST line block or grid table
        return line
    parts = CODE_SPAN.split(line)
    return "".join(p if i % 2 else re.sub(r"(?<!\\)\|", r"\\|", p) for i, p in enumerate(parts))


def _absolute_values_literal(app, what, name, obj, options, lines):
    """|x| and ||x|| in a docstring are absolute values and norms, never RST substitutions."""
    if what != "module":
        lines[:] = [_escape_bars(line) for line in lines]


def _module_docstring_verbatim(app, what, name, obj, options, lines):
    """Module docstrings are the derivations in plain text (equations with |x|, aligned
    formulas): show them as written, in a literal block, instead of parsing them as RST."""
    if what == "module" and any(line.strip() for line in lines):
        lines[:] = ["::", ""] + ["    " + line for line in lines] + [""]


def setup(app):
    app.connect("autodoc-skip-member", _skip_exported)
    app.connect("autodoc-process-docstring", _module_docstring_verbatim)
    app.connect("autodoc-process-docstring", _absolute_values_literal)
