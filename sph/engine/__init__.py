"""The SPH engine: kernel, neighbour search, pair physics, closures, walls, integrator and the
simulation loop."""
