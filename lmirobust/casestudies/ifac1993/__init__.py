"""The IFAC 1993 benchmark (Graebe 1993; thesis chapter 4): plant, stress levels, simulation, designs."""

from ..._lazy import exports

__all__ = ["ifac1993_nominal", "ifac1993_nominal_continuous", "ifac1993_uncertain", "ifac1993_complete_continuous",
           "parameter_box", "vertex_parameters", "vertex_plants", "NOMINAL_PARAMETERS", "STRESS_LEVELS", "EXTRA_LAG",
           "DEFAULT_SAMPLE_TIME"]
__getattr__, __dir__ = exports(__name__, dict.fromkeys(__all__, ".plant"))     # imported on first use
