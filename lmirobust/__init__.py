"""lmirobust: discrete-time robust control, every problem solved by LMIs and by closed forms.

The public API is listed in ``__all__``.  The documentation (``docs/``, built with
``python -m sphinx -b html docs docs/_build/html``) has a getting-started page, the user
guide (the notebooks), the conventions (discrete time only, lower LFT ``u = K y``, feedback
signs, discretisation), how verification works and what each tolerance means, and the API.
Methods and equation numbers are those of G. A. Murad, *Robust Multivariable Control of
Industrial Production Processes: A Discrete-Time Multi-Objective Approach*, PhD thesis
(c. 1995), "the thesis" in the docstrings.
"""

import sys
import types

from . import _lazy
from .exceptions import (
    AssumptionError,
    DimensionError,
    InaccurateSolutionWarning,
    InfeasibleError,
    InputTypeError,
    InvalidOptionError,
    IterationLimitError,
    LmiRobustError,
    LmiRobustWarning,
    SolverError,
    TimebaseError,
    UnsupportedError,
    VerificationError,
    VerificationWarning,
)

#: Where each public name lives.  They are imported on first use (PEP 562), so that ``import lmirobust`` and
#: ``lmirobust --help`` do not pay for python-control, cvxpy and scipy before anything needs them.
_SOURCES = {
    **dict.fromkeys(['h2_norm', 'hinf_norm'], ".analysis"),
    **dict.fromkeys(['DelayFactorization', 'add_delays', 'delay_factorization'], ".delays"),
    **dict.fromkeys(['feedback_from_imc', 'imc_2dof', 'imc_fir_syn', 'imc_from_feedback', 'imc_loop', 'imc_ncfsyn',
                     'imc_syn', 'lq_imf', 'lsdp_2dof', 'mixsyn', 'mixsyn_plant', 'musyn', 'ncfsyn',
                     'performance_weight', 'simulate_imc'], ".design"),
    **dict.fromkeys(['H2SeparationResult', 'control_diagnostic_syn', 'diagnostic_limits', 'h2_control_diagnostic'],
                    ".design.control_diagnostics"),
    **dict.fromkeys(['Inequality', 'MoiResult', 'moi'], ".design.moi"),
    **dict.fromkeys(['ChannelBound', 'MultiObjectiveResult', 'h2hinfsyn'], ".multiobjective"),
    **dict.fromkeys(['LmiRegion', 'damping', 'disc'], ".regions"),
    **dict.fromkeys(['GapMetric', 'gapmetric'], ".gap"),
    **dict.fromkeys(['ModelVerdict', 'RobustnessReport', 'robustness_report'], ".report"),
    **dict.fromkeys(['PolytopicResult', 'VertexCheck', 'polytopic_state_feedback'], ".polytopic"),
    **dict.fromkeys(['mu_lower_bound', 'mu_sweep', 'mu_upper_bound', 'robust_performance'], ".mu"),
    **dict.fromkeys(['CoprimeFactors', 'ncf'], ".ncf"),
    **dict.fromkeys(['mu_plot', 'sigma_plot'], ".plotting"),
    **dict.fromkeys(['DiskMargin', 'diskmargin'], ".margins"),
    **dict.fromkeys(['ncf_gamma_opt', 'ncf_margin'], ".robust_stabilization"),
    **dict.fromkeys(['balred', 'hankel_singular_values', 'ncf_reduce'], ".reduction"),
    **dict.fromkeys(['ControlDiagnosticResult', 'CrossCheck', 'ImcLoop', 'ImcResult', 'LoopMaps', 'LoopShapingResult',
                     'MuResult', 'MuSweep', 'MusynResult', 'NormResult', 'ReductionResult',
                     'RobustAnalysis', 'SolverInfo', 'SynthesisResult', 'TwoDofResult',
                     'VerificationReport'], ".results"),
    **dict.fromkeys(['UncertainMatrix', 'UncertainSystem', 'ureal', 'uss'], ".uncertain"),
    **dict.fromkeys(['RobustStabilityMargin', 'WorstCaseGain', 'robust_stability', 'worst_case_gain'],
                    ".uncertain.robust"),
    **dict.fromkeys(['WorstCaseResponse', 'worst_case_step'], ".uncertain.worst_case"),
    **dict.fromkeys(['sampled_stability_margin'], ".uncertain.sampled_margin"),
    **dict.fromkeys(['h2_state_feedback', 'h2_syn', 'hinf_state_feedback', 'hinf_syn', 'lqg'], ".synthesis"),
    **dict.fromkeys(['GeneralizedPlant', 'as_discrete', 'c2d', 'discretize_weight', 'feedback_loop', 'lft', 'minreal',
                     'spectral_radius', 'tf2ss'], ".systems"),
    **dict.fromkeys(['crosscheck', 'verify'], ".verify"),
}
#: Public functions that share their name with a module of the package (``lmirobust.verify``,
#: ``lmirobust.ncf``): the import system would bind the module to the package attribute when the module is
#: first imported; :class:`_Package` keeps the function there, as the eager imports of earlier versions did.
_SHADOWED = frozenset(name for name in _SOURCES if _SOURCES[name] == f".{name}")


__getattr__, __dir__ = _lazy.exports(__name__, _SOURCES)


class _Package(types.ModuleType):
    """The package module: a submodule named like a public function does not replace the function."""

    def __setattr__(self, name, value):
        if name in _SHADOWED and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Package

__version__ = "0.1.0"

__all__ = [
    # systems
    "as_discrete", "tf2ss", "minreal", "c2d", "discretize_weight", "GeneralizedPlant", "lft", "feedback_loop",
    "spectral_radius",
    # analysis
    "hinf_norm", "h2_norm", "diskmargin", "DiskMargin", "gapmetric", "GapMetric", "robustness_report",
    "RobustnessReport", "ModelVerdict",
    # synthesis
    "hinf_syn", "h2_syn", "hinf_state_feedback", "h2_state_feedback", "lqg", "mixsyn", "mixsyn_plant",
    "performance_weight", "musyn", "MusynResult",
    # multi-objective (LMI only) and pole regions
    "h2hinfsyn", "MultiObjectiveResult", "ChannelBound", "disc", "damping", "LmiRegion",
    "polytopic_state_feedback", "PolytopicResult", "VertexCheck",
    # coprime factors and robust stabilization
    "ncf", "CoprimeFactors", "ncf_gamma_opt", "ncf_margin", "ncfsyn", "LoopShapingResult", "lsdp_2dof",
    "TwoDofResult",
    # structured singular value
    "mu_upper_bound", "mu_lower_bound", "mu_sweep", "robust_stability", "robust_performance", "MuResult",
    "MuSweep", "RobustAnalysis",
    # uncertain parameters (real μ)
    "ureal", "uss", "UncertainMatrix", "UncertainSystem", "worst_case_gain", "RobustStabilityMargin", "WorstCaseGain",
    "worst_case_step", "WorstCaseResponse", "sampled_stability_margin",
    # the method of inequalities (chapter 4)
    "moi", "MoiResult", "Inequality",
    # integrated control and diagnostics (chapter 9)
    "control_diagnostic_syn", "ControlDiagnosticResult", "h2_control_diagnostic", "H2SeparationResult",
    "diagnostic_limits",
    # internal model control and delays
    "imc_from_feedback", "feedback_from_imc", "imc_loop", "simulate_imc", "imc_syn", "imc_fir_syn", "imc_ncfsyn",
    "imc_2dof", "lq_imf", "ImcResult", "ImcLoop", "delay_factorization", "DelayFactorization", "add_delays",
    # reduction
    "hankel_singular_values", "balred", "ncf_reduce", "ReductionResult",
    # verification and plots (matplotlib is imported only when a plot is drawn)
    "verify", "crosscheck", "sigma_plot", "mu_plot",
    # results
    "NormResult", "SynthesisResult", "VerificationReport", "CrossCheck", "SolverInfo", "LoopMaps",
    # errors and warnings
    "LmiRobustError", "DimensionError", "TimebaseError", "AssumptionError", "InputTypeError",
    "InvalidOptionError", "InfeasibleError", "SolverError", "VerificationError", "IterationLimitError",
    "UnsupportedError", "LmiRobustWarning", "InaccurateSolutionWarning", "VerificationWarning",
]
