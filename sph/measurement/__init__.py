"""Measuring an SPH jump from particle states, and when a flume run has converged."""
