"""The glass-tube production process (thesis chapters 7–8): surrogate, identification, 2-DOF IMC study."""

from .plant import (MEASURES, OPEN_LOOP_NOISE, SAMPLE_TIME, TABLE_7_2_GAINS, TABLE_8_2_CONDITION, TABLE_8_3_DELAYS,
                    condition_number, model_bank, noise_model, process, static_gain)

__all__ = ["process", "model_bank", "noise_model", "condition_number", "static_gain", "MEASURES", "SAMPLE_TIME",
           "TABLE_7_2_GAINS", "TABLE_8_2_CONDITION", "TABLE_8_3_DELAYS", "OPEN_LOOP_NOISE"]
