"""The design methods of the IFAC 1993 study, in a module that imports nothing (the console script's
argument parser reads them without loading the study)."""

#: Method names of ``lmirobust ifac93 --method`` (``adaptive`` is the level-3 mixsyn design with Fig. 4.4).
METHODS = ("pi", "pid", "lqg", "mixsyn", "lsdp", "lsdp-prefilter", "lsdp-2dof", "mu", "adaptive")
