"""Sphinx configuration: API pages from numpydoc docstrings, the user guide from the notebooks (myst-nb)."""

import os

import lmirobust

project = "lmirobust"
author = "lmirobust developers"
release = lmirobust.__version__
extensions = ["sphinx.ext.autodoc", "sphinx.ext.autosummary", "sphinx.ext.mathjax", "numpydoc", "myst_nb"]
autosummary_generate = True
autodoc_default_options = {"members": True}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
exclude_patterns = ["_build", "**.ipynb_checkpoints"]
html_theme = "furo"          # full-width code and tables (alabaster's fixed column made them scroll)
copyright = "2026, lmirobust developers"
nb_merge_streams = True       # a cell's printed lines in one block (a table printed row by row stays one table)
suppress_warnings = ["autosummary.import_cycle"]
# The notebooks write their formulas in dollar math ($…$, $$…$$, amsmath environments): myst parses them into
# math nodes, which sphinx.ext.mathjax renders.
myst_enable_extensions = ["dollarmath", "amsmath"]

# The notebooks are executed by the test suite (tests/test_notebooks.py) and their outputs are refreshed by
# docs/refresh_notebooks.py; the site shows the stored outputs.  LMIROBUST_DOCS_EXECUTE=1 re-executes them
# during the build instead (about two minutes).
nb_execution_mode = "force" if os.environ.get("LMIROBUST_DOCS_EXECUTE") == "1" else "off"
nb_execution_timeout = 900
nb_execution_raise_on_error = True
