"""The thesis's case studies, each a package of one shape (plant, designs, study, figures, regenerate, data).

* :mod:`~lmirobust.casestudies.ifac1993` — the IFAC 1993 benchmark (chapter 4);
* :mod:`~lmirobust.casestudies.glasstube` — the glass-tube process (chapters 7–8, surrogate model);
* :mod:`~lmirobust.casestudies.jet_engine` — integrated control and diagnostics (chapter 9, surrogate model);
* :mod:`~lmirobust.casestudies.distillation` — the textbook distillation column of the μ examples.

The library never imports these (a test reads the import graph); the console script and the demo run them.
"""

from .._lazy import exports

_SOURCES = {**dict.fromkeys(["MuProblem", "distillation_robust_performance"], ".distillation"),
            **dict.fromkeys(["NOMINAL_PARAMETERS", "ifac1993_nominal", "ifac1993_nominal_continuous",
                             "ifac1993_uncertain"], ".ifac1993")}
__getattr__, __dir__ = exports(__name__, _SOURCES)     # imported on first use (lmirobust._lazy)

__all__ = ["ifac1993_nominal", "ifac1993_nominal_continuous", "ifac1993_uncertain", "distillation_robust_performance", "MuProblem"]
