"""Sensing: a simulated laser and the paper's Algorithm 1 grid mapping."""
