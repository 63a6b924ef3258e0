"""Mesh-based and analytic references for hydraulic jumps (1D shallow water, Belanger), and the
bottom layer's shared pieces: the scene file, the errors, the measurement of a jump from
profiles and series, and atomic file writes."""
