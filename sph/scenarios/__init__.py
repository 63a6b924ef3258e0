"""The SPH scenes: the jump flume and its open boundaries, the reservoir release, the verification
scenes."""
