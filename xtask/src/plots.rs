//! Plots shared by the experiments.
