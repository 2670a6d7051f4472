"""Sphinx configuration: API pages from numpydoc docstrings."""

import lmirobust

project = "lmirobust"
author = "lmirobust developers"
release = lmirobust.__version__
extensions = ["sphinx.ext.autodoc", "sphinx.ext.autosummary", "sphinx.ext.mathjax", "numpydoc"]
autosummary_generate = True
autodoc_default_options = {"members": True}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
exclude_patterns = ["_build", "notebooks", "**.ipynb_checkpoints"]
html_theme = "alabaster"
suppress_warnings = ["autosummary.import_cycle"]
