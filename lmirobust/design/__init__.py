"""Generalized-plant builders: mixed sensitivity, loop shaping, D-K iteration, internal model control."""

from .loopshaping import lsdp_2dof, ncfsyn
from .mixsyn import mixsyn, mixsyn_plant
from .musyn import musyn
from .imc import feedback_from_imc, imc_from_feedback, imc_loop, simulate_imc
from .imc.two_dof import imc_2dof
from .imc.fir import imc_fir_syn
from .imc.lqimf import lq_imf
from .imc.ncf import imc_ncfsyn
from .imc.syn import imc_syn
from .moi import Inequality, MoiResult, moi
from .weights import performance_weight

__all__ = ["lsdp_2dof", "mixsyn", "mixsyn_plant", "musyn", "ncfsyn", "performance_weight", "imc_from_feedback",
           "feedback_from_imc", "imc_loop", "simulate_imc", "imc_syn", "imc_fir_syn", "imc_ncfsyn", "imc_2dof", "lq_imf", "moi", "MoiResult", "Inequality"]
