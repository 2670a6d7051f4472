"""lmirobust: discrete-time robust control, every problem solved by LMIs and by closed forms.

The public API is listed in ``__all__``.  The documentation (``docs/``, built with
``python -m sphinx -b html docs docs/_build/html``) has a getting-started page, the user
guide (the notebooks), the conventions (discrete time only, lower LFT ``u = K y``, feedback
signs, discretisation), how verification works and what each tolerance means, and the API.
Methods and equation numbers are those of G. A. Murad, *Robust Multivariable Control of
Industrial Production Processes: A Discrete-Time Multi-Objective Approach*, PhD thesis
(c. 1995), "the thesis" in the docstrings.
"""

from .analysis import h2_norm, hinf_norm
from .delays import DelayFactorization, add_delays, delay_factorization
from .design import (feedback_from_imc, imc_2dof, imc_fir_syn, imc_from_feedback, imc_loop, imc_ncfsyn, imc_syn,
                     lq_imf, lsdp_2dof, mixsyn, mixsyn_plant, musyn, ncfsyn, performance_weight, simulate_imc)
from .design.control_diagnostics import (H2SeparationResult, control_diagnostic_syn, diagnostic_limits,
                                          h2_control_diagnostic)
from .design.moi import Inequality, MoiResult, moi
from .exceptions import (
    AssumptionError,
    DimensionError,
    InaccurateSolutionWarning,
    InfeasibleError,
    InputTypeError,
    InvalidOptionError,
    IterationLimitError,
    UnsupportedError,
    LmiRobustError,
    LmiRobustWarning,
    SolverError,
    TimebaseError,
    VerificationError,
    VerificationWarning,
)
from .mu import mu_lower_bound, mu_sweep, mu_upper_bound, robust_performance
from .ncf import CoprimeFactors, ncf
from .plotting import mu_plot, sigma_plot
from .robust_stabilization import ncf_gamma_opt, ncf_margin
from .reduction import balred, hankel_singular_values, ncf_reduce
from .results import (ControlDiagnosticResult, CrossCheck, ImcLoop, ImcResult, LoopMaps, LoopShapingResult, MuResult, MusynResult, MuSweep,
                      NormResult,
                      ReductionResult, RobustAnalysis, SolverInfo, SynthesisResult, TwoDofResult,
                      VerificationReport)
from .uncertain import UncertainMatrix, UncertainSystem, ureal, uss
from .uncertain.robust import RobustStabilityMargin, WorstCaseGain, robust_stability, worst_case_gain
from .synthesis import h2_state_feedback, h2_syn, hinf_state_feedback, hinf_syn, lqg
from .systems import (GeneralizedPlant, as_discrete, c2d, discretize_weight, feedback_loop, lft, minreal,
                      spectral_radius, tf2ss)
from .verify import crosscheck, verify

__version__ = "0.1.0"

__all__ = [
    # systems
    "as_discrete", "tf2ss", "minreal", "c2d", "discretize_weight", "GeneralizedPlant", "lft", "feedback_loop",
    "spectral_radius",
    # analysis
    "hinf_norm", "h2_norm",
    # synthesis
    "hinf_syn", "h2_syn", "hinf_state_feedback", "h2_state_feedback", "lqg", "mixsyn", "mixsyn_plant",
    "performance_weight", "musyn", "MusynResult",
    # coprime factors and robust stabilization
    "ncf", "CoprimeFactors", "ncf_gamma_opt", "ncf_margin", "ncfsyn", "LoopShapingResult", "lsdp_2dof",
    "TwoDofResult",
    # structured singular value
    "mu_upper_bound", "mu_lower_bound", "mu_sweep", "robust_stability", "robust_performance", "MuResult",
    "MuSweep", "RobustAnalysis",
    # uncertain parameters (real μ)
    "ureal", "uss", "UncertainMatrix", "UncertainSystem", "worst_case_gain", "RobustStabilityMargin", "WorstCaseGain",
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
