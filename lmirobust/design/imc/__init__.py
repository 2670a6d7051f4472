"""Internal model control (thesis chapters 5 and 8): the loop, and every IMC synthesis.

* :mod:`~lmirobust.design.imc.loop`: K ↔ Q, the loop maps with model error, system type, the Type-2
  correction, detuning filters (§5.2);
* :mod:`~lmirobust.design.imc.syn`: the 1-, 2- and 4-block H∞ IMC problems (:func:`imc_syn`, §5.3);
* :mod:`~lmirobust.design.imc.fir`: the convex FIR Youla-Q bound (:func:`imc_fir_syn`);
* :mod:`~lmirobust.design.imc.lqimf`: the LQ-IMF baseline of §8.3 (:func:`lq_imf`);
* :mod:`~lmirobust.design.imc.ncf`: NCF robust stabilization in IMC form (:func:`imc_ncfsyn`, §5.4, 3.55);
* :mod:`~lmirobust.design.imc.two_dof`: the 2-DOF IMC design of §5.5 (:func:`imc_2dof`, Type 1 or 2).
"""

from .fir import fir_system, imc_fir_syn
from .loop import (detuning_filter, feedback_from_imc, imc_from_feedback, imc_loop, imc_robust_stability,
                   simulate_imc, stable_model, static_gain, system_type, type1_scaling, type2_correction)
from .lqimf import lq_imf
from .ncf import conjecture_5_4_1, imc_ncfsyn, ncf_imc_plant
from .syn import imc_plant, imc_syn
from .two_dof import conjecture_5_5_1, imc_2dof, imc_2dof_plant

__all__ = ["imc_from_feedback", "feedback_from_imc", "imc_loop", "static_gain", "type1_scaling", "system_type",
           "type2_correction", "detuning_filter", "imc_robust_stability", "stable_model", "simulate_imc",
           "imc_plant", "imc_syn", "imc_fir_syn", "fir_system", "lq_imf", "imc_ncfsyn", "ncf_imc_plant",
           "conjecture_5_4_1", "imc_2dof", "imc_2dof_plant", "conjecture_5_5_1"]
