"""Integrated control and diagnostics: the 4-DOF controller (thesis chapter 9).

``interconnection`` (failure models 9.1–9.4, the maps 9.5, the regulator form 9.6–9.10,
well-posedness), ``youla`` (the Youla parameterization, Theorem 9.4.1, Fig. 9.8), ``limits`` (§9.4.2), ``h2``
(§9.5: separation of the H2 modules), ``hinf`` (§9.6: ``control_diagnostic_syn``).
"""

from .h2 import H2SeparationResult, control_diagnostic_h2_plant, h2_control_diagnostic
from .hinf import control_diagnostic_plant, control_diagnostic_syn, shaped_series
from .interconnection import check_well_posed, failure_plant, failure_signal, four_dof_plant, nominal_maps
from .limits import DiagnosticLimits, diagnostic_limits, require_step_tracking
from .youla import left_factors, youla_4dof

__all__ = ["control_diagnostic_syn", "control_diagnostic_plant", "shaped_series", "h2_control_diagnostic",
           "control_diagnostic_h2_plant", "H2SeparationResult", "failure_plant", "four_dof_plant",
           "nominal_maps", "check_well_posed", "failure_signal", "diagnostic_limits", "DiagnosticLimits",
           "require_step_tracking", "youla_4dof", "left_factors"]
