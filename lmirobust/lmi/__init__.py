"""The LMI route, and the public LMI layer (:mod:`lmirobust.lmi.layer`).

``lmirobust.lmi.LmiProblem``, :func:`block`, :func:`trace` and :func:`exactly_positive_definite` are the
layer users write their own LMI problems with; the modules ``norms``, ``hinf``, ``h2``, ``mu``, ... are
the LMI route's back-ends of the library's problems (internal: use the front doors ``lmirobust.hinf_syn``,
``lmirobust.hinf_norm``, ...).
"""

from .layer import (InfeasibilityCertificate, Lmi, LmiCertificate, LmiCheck, LmiProblem, block,
                    exactly_positive_definite, trace)

__all__ = ["LmiProblem", "Lmi", "LmiCertificate", "LmiCheck", "InfeasibilityCertificate", "block", "trace",
           "exactly_positive_definite"]
