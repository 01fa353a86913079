"""Tolerances, in one place, each with the reason for its value.

Functions that use one take an explicit ``tol=`` override; these are only the defaults.
All lengths are relative to a reference length stated per constant.
"""

from __future__ import annotations

#: Two consecutive loop points closer than this fraction of the loop's bounding-box diagonal
#: are one point. Aerofoil files are printed with 5-16 decimals; 1e-12 keeps every distinct
#: printed point while removing exact repeats and the repeated closing point.
DUPLICATE_POINT_REL = 1e-12

#: A loop vertex whose two edges turn by less than this angle (radians) is collinear and is
#: removed, unless it is a feature vertex. 1e-9 rad only catches numerically straight runs,
#: never a real (if small) change of slope in a dense aerofoil file.
COLLINEAR_ANGLE = 1e-9

#: A vertex whose edges turn by more than this (radians, i.e. interior angle below 180-60=120
#: degrees seen from the solid) is a sharp feature: a trailing-edge corner or a cusp.
FEATURE_TURN_ANGLE = 1.0471975511965976  # 60 degrees

#: Relative tolerance of the tiling check: block areas must sum to the domain area to this.
AREA_SUM_REL = 1e-9

#: A block vertex within this fraction of the domain's bounding-box diagonal from a loop lies
#: on that loop. Hand-made topologies give vertices to 6+ digits; 1e-7 accepts those and
#: rejects vertices that are visibly off the wall.
ON_LOOP_REL = 1e-7

#: Two segments whose closest approach is below this fraction of the reference length (the
#: domain's, or a lone loop's, bounding-box diagonal) touch. 1e-10 is well above the rounding
#: of the orientation predicate in float64 for coordinates of order the diagonal (~1e-16 relative,
#: times a few operations) and far below the 5-decimal print precision of aerofoil files (1e-5).
SEGMENT_TOUCH_REL = 1e-10

#: A blunt trailing edge's base (the segment joining the two corner vertices) is at most this
#: fraction of the chord. Blunt bases in practice are 0.1-2 % of chord; 5 % leaves margin and
#: stays well below any real surface panel between two sharp corners elsewhere (a cove step).
BLUNT_TE_MAX_REL = 0.05

#: Each corner of a blunt trailing-edge base turns by at least this (radians; 30 degrees). A
#: base square to the surfaces turns ~90 degrees at each corner; skewed bases (30P-30N flap:
#: 104 + 58 degrees) stay well above 30, while the smooth neighbours of a sharp edge turn a few.
BLUNT_TE_CORNER_MIN_TURN = 0.5235987755982988  # 30 degrees

#: A trailing edge turns (in total over its one or two corner vertices) by more than this
#: (radians; 150 degrees). A sharp trailing edge of wedge angle below 30 degrees qualifies, and
#: so does a blunt base whose two ~90-degree corners add up to ~180 degrees.
TRAILING_EDGE_MIN_TURN = 2.6179938779914944  # 150 degrees

#: Points per full circle on a circular far field (and pro rata on the C-shaped one's arc), so
#: that neighbouring far-field segments turn by 360/256 = 1.4 degrees, far from a feature.
FARFIELD_CIRCLE_POINTS = 256

#: Numerical tolerance of the gap solve in :func:`mbtopo.geometry.assembly.deploy`, relative to the
#: main element's chord. brentq converges to this; the tests ask for 1e-9 absolute at chord 1.
DEPLOY_XTOL_REL = 1e-13

#: Given interior curve points (``interior_points`` of ``Topology.from_blocks``) must start and
#: end within this fraction of the domain diagonal of the curve's two vertices; they are then
#: moved onto the vertices exactly. Same reasoning and value as ON_LOOP_REL.
CURVE_END_REL = 1e-7

#: Grid cell size of the segment-crossing search, as a multiple of the median segment length.
#: Around 2 keeps most cells to a handful of segments while long far-field segments cover few
#: cells; it changes only speed, never the answer.
CROSSING_GRID_FACTOR = 2.0

#: Largest coordinate magnitude a file may hold. Areas and cross products square coordinates;
#: 1e100 keeps those (1e200) far from float64 overflow (1.8e308), and no real geometry, in any
#: unit, comes near it.
MAX_COORDINATE = 1e100

#: The crossing search stops after this many crossing segment pairs: a badly folded topology
#: (everything collapsed onto a point is quadratic in the segment count) is reported quickly,
#: and diagnostics()["crossings"] saturates at this value.
MAX_CROSSINGS_LISTED = 10_000

# --- topology processing (mbtopo.process) -------------------------------------------------

#: Smoothing of the corner-angle cost for gradient methods, radians: |x|^1.1 is replaced by
#: (x^2 + eps^2)^0.55 - eps^1.1 (ALGORITHMS.md §5.5). 1e-3 rad = 0.06 degrees: far below any
#: angle difference that matters for a grid, and large enough that the second derivative at
#: x = 0 stays finite, so L-BFGS's line search does not stall at a right angle.
PROCESS_SMOOTH_EPS = 1e-3

#: Random search stops once C_t changed by less than this fraction over two consecutive
#: windows of 2000 trials per interior curve: "converged to three significant figures" (paper §2.5, ALGORITHMS §9.11).
PROCESS_CONV_REL = 5e-4

#: Initial d_max of random moves as a fraction of the curve's point spacing l/(p-1) (§9.10);
#: adapted afterwards to keep the acceptance ratio within 0.2-0.5.
PROCESS_D_SCALE = 0.25

#: Seconds between calls of the progress callback (and of the Ctrl-C check) during a run.
PROCESS_PROGRESS_SECONDS = 0.25
