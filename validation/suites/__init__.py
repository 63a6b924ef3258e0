"""The report's suites, one module each, named by what they check: the SPH engine's
verification (sph_engine), the 1D model's (swe1d), the smooth bed across Froude numbers
(froude), accuracy against speed (accuracy), the corrugated beds (corrugated), the source
paper's configuration (paper), its validation case (lopez) and where each method fails
(stability)."""
