"""Settings the report's flume suites share.

``FLUME_VISCOSITY``: the viscous closure of the report's smooth-bed SPH flume runs
(``sph_default``, ``froude_sph``, ``accuracy_speed``) and of data/scenes/smooth_f4.toml:
``"eddy"``, the artificial viscosity plus a uniform eddy viscosity of 0.05 q with a free-slip
bed (:class:`sph.scenarios.flume.Flume`). Measured against the artificial viscosity alone and the
paper's laminar + SPS model in docs/flume.md, "The eddy-viscosity closure": at F1 = 4 and 10
particles per y1 it brings y2 from 10-15 % to 2.9 % below Belanger's.

``CORRUGATED_VISCOSITY``: the closure of the corrugated-bed suite, all four beds alike (its
smooth bed is run with it too, so the comparison is like for like): ``"mixing_length"``, the
artificial viscosity plus the mixing-length eddy viscosity (:mod:`sph.engine.closures`; its outer
constant from the smooth bed at F1 = 4, every corrugated bed a prediction). With the
artificial viscosity alone the smooth bed's jet does not mix (y2 10-15 % low) and the beds
barely differ (docs/flume.md).

``CORRUGATED_START_TAILWATER``: the tailgate controller of that suite starts from 0.8 of
Belanger's y2, below the tailwater any bed needs, for every bed alike. A jump swept towards
the outlet by too low a tailwater comes back as the controller raises it; one pushed against
the gate by too high a tailwater does not: started at Belanger's y2, every corrugated jump
under the mixing-length closure reached the gate within 5 s (docs/flume.md, "The
mixing-length closure").

``PAPER_CONFIGURATION``: the source paper's SPH as it describes it, for the side-by-side
runs: its bed and gate as lines of repulsive particles (its eq. 20, Monaghan & Kos 1999), the
laminar viscosity with the SPS stress (its SPH2, no artificial viscosity) and the MLS density
filter (its eqs. 13-18). The paper does not give the filter's interval; 30 steps lies within
the 20-40 steps usual for it (the still-water tank's tests use 20).

A cached result of another closure is not reused: every cache key includes the package
source, and the suites that reuse ``sph_default`` compare its closure with theirs.
"""

from __future__ import annotations

FLUME_VISCOSITY = "eddy"
CORRUGATED_VISCOSITY = "mixing_length"
CORRUGATED_START_TAILWATER = 0.8
PAPER_CONFIGURATION: dict[str, str | int] = {"viscosity": "sps", "boundary": "repulsive",
                                             "mls_every": 30}
