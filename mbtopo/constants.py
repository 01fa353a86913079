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

# --- export (mbtopo.io) --------------------------------------------------------------------

#: A curve distribution whose intervals differ by less than this fraction of their mean is
#: written to blockMesh as uniform (expansion ratio 1). 1e-9 only catches numerically uniform
#: distributions: a real 1.001 stretching over 100 cells spreads its intervals by 10 %.
GRADING_UNIFORM_RTOL = 1e-9

#: Default spanwise thickness of a 2-D grid extruded one cell for OpenFOAM and 3-D formats,
#: as a fraction of the largest in-plane extent of the grid. The value never enters a 2-D
#: solution (frontAndBack is empty); 1e-2 keeps checkMesh's 3-D aspect-ratio term harmless.
EXTRUDE_THICKNESS_REL = 1e-2

# --- grid generation (mbtopo.grid) ---------------------------------------------------------

#: Vinokur stretching falls back to the identity map u = xi when |B - 1| is below this, where
#: B = 1/(N sqrt(s0 s1)). Below it the root of sinh(y)/y = B is y < 2.5e-6, and the end
#: spacings of the identity differ from the requested ones by under 1e-12 relative.
VINOKUR_UNIFORM_TOL = 1e-12

#: Absolute tolerance on the root y of sinh(y)/y = B (or sin(y)/y = B) in Vinokur's stretching.
#: End spacings depend on y smoothly, so a root to 1e-15 gives them to ~1e-13 relative.
VINOKUR_ROOT_XTOL = 1e-15

#: Relative tolerance to which :func:`mbtopo.grid.distribution.cluster` matches the ACTUAL
#: first and last interval lengths (not the end derivatives) to the requested ones. 1e-10 is
#: far inside the 5 % the wall spacing must be kept to, and reached in under 20 iterations.
CLUSTER_SPACING_RTOL = 1e-10

#: Samples per processed-polyline segment used to measure the arclength of an interior curve's
#: spline (for placing nodes by arclength). 16 gives the arclength to ~1e-7 relative on the
#: gently curved curves of a processed topology, far finer than any cell.
SPLINE_ARCLENGTH_SAMPLES = 16

#: Elliptic smoothing stops when the largest node move of a sweep, relative to the local cell
#: size, falls below this (ALGORITHMS.md 6.3 recommends 1e-6).
SMOOTH_TOL = 1e-6

#: Relative tolerance for matching interface nodes of a MultiBlockGrid (fraction of the grid's
#: bounding-box diagonal). Shared nodes are copied, so they agree bit for bit; 1e-12 only
#: absorbs a save/load through text formats.
INTERFACE_MATCH_REL = 1e-12

#: Given interior curve points (``interior_points`` of ``Topology.from_blocks``) must start and
#: end within this fraction of the domain diagonal of the curve's two vertices; they are then
#: moved onto the vertices exactly. Same reasoning and value as ON_LOOP_REL.
CURVE_END_REL = 1e-7

#: Voronoi vertices of the medial axis closer than this fraction of the domain's bounding-box
#: diagonal are one node. Co-circular sites (squares, regular polygons) give zero-length Voronoi
#: edges whose two ends CGAL constructs in double precision, a few ulps apart; 1e-9 merges those
#: (the value the prototype used, ALGORITHMS.md section 14) and is far below the spacing of real
#: Voronoi vertices in aerofoil data, which is set by the point spacing (1e-4 chord and up).
MEDIAL_MERGE_REL = 1e-9

#: Default number of samples on every Voronoi piece of the medial axis (lines and parabolic arcs
#: alike, end points included). Samples lie exactly on the arc; 9 resolves the curvature of a
#: parabolic piece for plotting and for distance checks at little cost.
MEDIAL_SAMPLES_PER_EDGE = 9

#: Pruning (ALGORITHMS.md section 3.8 rule 2): a leaf chain that ends at a convex boundary
#: vertex whose interior angle is at least this (degrees) is a discretisation artefact of a
#: smooth convex curve. 135 degrees is the END/SIDE boundary of the k(alpha) classification;
#: the prototype found it removed all 99 (NLR 7301) and 156 (30P-30N) spurious branches and
#: kept the branches to trailing edges, cove lips and cusps.
MEDIAL_PRUNE_MIN_ANGLE_DEG = 135.0

#: Largest coordinate magnitude a file may hold. Areas and cross products square coordinates;
#: 1e100 keeps those (1e200) far from float64 overflow (1.8e308), and no real geometry, in any
#: unit, comes near it.
MAX_COORDINATE = 1e100

#: Control functions phi, psi taken from the algebraic grid are clipped to [-CONTROL_CLIP,
#: CONTROL_CLIP]. |phi| < 2 keeps every neighbour weight of the point update positive; a
#: geometric stretching of ratio r gives |phi| = 2|r - 1|/(r + 1), so 1.9 passes ratios up to 39.
CONTROL_CLIP = 1.9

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

#: L-BFGS with ``early_stop``: an inner loop (a-bar, b-bar frozen) stops once the smoothed cost
#: fell by less than PROCESS_LBFGS_TOL of itself over the last PROCESS_LBFGS_WINDOW accepted
#: steps, and the outer loop once C_t after a refresh changed by less than PROCESS_CONV_REL from
#: the previous refresh (docs/cost-function.md, "Stopping"; constants chosen by measurement there).
PROCESS_LBFGS_WINDOW = 50
PROCESS_LBFGS_TOL = 2e-4

#: Initial d_max of random moves as a fraction of the curve's point spacing l/(p-1) (§9.10);
#: adapted afterwards to keep the acceptance ratio within 0.2-0.5.
PROCESS_D_SCALE = 0.25

#: Seconds between calls of the progress callback (and of the Ctrl-C check) during a run.
PROCESS_PROGRESS_SECONDS = 0.25
#: Interval assignment gives a chord class holding a wall-normal line at least the cells that
#: reach the line's length from the wall spacing at this geometric growth ratio per cell. 1.2 is
#: the usual upper limit for smoothness of near-wall grids (ALGORITHMS.md 6.4: < 1.2-1.3).
GRID_MAX_GROWTH = 1.2
#: Rule 1c of mbtopo.grid.spacing (two wall curves at a block corner both take the wall
#: spacing there) applies to a wall curve only if its cells reach its length from the wall
#: spacing at this growth ratio: with fewer, the column of cells along the other wall is a
#: sliver (the 30P-30N gallery cove block, 3 cells a side: aspect ratio 9463, which checkMesh
#: fails).
GRID_TWO_WALL_GROWTH = 2.0

#: Largest grid (cells) mbtopo.grid.generate builds. TFI and smoothing hold about 200 bytes per
#: node in temporaries, so 2e7 cells need ~4 GB; a larger request (a tiny spacing= by mistake)
#: is refused before any allocation instead of exhausting memory.
GRID_MAX_CELLS = 20_000_000

# --- gallery (mbtopo.gallery) ---

#: Slack (degrees) allowed when the gallery calls a sweep of corner angles monotone: the random
#: optimiser stops once C_t has converged to three significant figures (PROCESS_CONV_REL), which
#: leaves angle noise of a few hundredths of a degree between otherwise ordered runs.
GALLERY_MONOTONE_TOL_DEG = 0.05

#: Two processed topologies "reach the same cost" in the gallery when their final C_t differ by
#: less than this fraction of the smaller one (the paper compares its Williams A and B by eye).
GALLERY_SAME_COST_REL = 0.05

#: A k_e (or k_v) "has an effect" in a gallery sweep when the measured quantity moves by more
#: than this fraction of its value at weight 0.
GALLERY_EFFECT_REL = 0.05

# --- automatic topology (mbtopo.topology.generate; docs/automatic-topology.md) -----------------
#: Block size as a fraction of the local feature size (distance to the medial axis): about two
#: blocks between a wall and the medial axis, so a gap of width 2r gets about 4 across.
AUTOTOPO_LFS_FACTOR = 0.5
#: Largest turning (radians) of the wall over one boundary block side: 20 degrees keeps the
#: sagitta of a block side below 4 % of its length (30 deg), so straight interior lines cannot cross it.
AUTOTOPO_MAX_TURN = 0.5235987755982988
#: Growth of the block size per unit distance (boundary and interior): a neighbour is at most
#: about 1.5 times its neighbour's size, the usual limit for smooth multiblock layouts.
AUTOTOPO_GRADING = 0.8
#: Growth of the size field per unit distance from the walls into the domain.
AUTOTOPO_INTERIOR_GRADING = 0.8
#: Smallest block size relative to the domain diagonal: a floor against a zero feature size.
AUTOTOPO_MIN_SIZE_REL = 1e-5
#: Largest block size relative to the domain diagonal.
AUTOTOPO_MAX_SIZE_REL = 0.15
#: A vertex is a sharp trailing edge (a wake starts there) when the domain angle at it is at
#: least this (degrees): k >= 4 blocks meet there by the k(alpha) rule of ALGORITHMS.md.
AUTOTOPO_SHARP_TE_DEG = 315.0
#: Points along a wake's ray at which its clearance to the other elements and earlier wakes is
#: sampled to find where it has halved (generate.wake._clearance_stop; bisection refines it).
AUTOTOPO_WAKE_SAMPLES = 256
#: Two triangles are merged into one quad only if every corner of it is within this of 90 deg.
AUTOTOPO_PAIR_MAX_DEV_DEG = 60.0
#: Lines of block edges are dissolved (two rows of blocks merged) only if every merged block keeps
#: its corners within these (degrees): ALGORITHMS.md §4.2 rule 7, the corners the processing
#: targets of docs/automatic-topology.md can still reach [30, 150] from.
AUTOTOPO_DISSOLVE_MIN_DEG = 45.0
AUTOTOPO_DISSOLVE_MAX_DEG = 150.0
#: ... and if the two block edges that become one side at a removed vertex turn by at most this
#: (degrees): a larger kink is a corner in disguise.
AUTOTOPO_DISSOLVE_MAX_KINK_DEG = 30.0
#: Pairing the triangles by chords (mbtopo.topology.generate.quads.chord_split): repair steps
#: after the greedy pass before falling back to the midpoint split of every face, and the seed
#: of their random choices (fixed: generate is deterministic).
AUTOTOPO_MATCH_REPAIRS = 500
AUTOTOPO_MATCH_SEED = 20241214
#: Steps (search nodes) of the exhaustive pairing (Algorithm X) tried when the greedy pairing and
#: the merging of lonely triangles fail, before the midpoint split of every face.
AUTOTOPO_MATCH_EXACT_STEPS = 200_000
#: Rounds of merging unpaired (or only wall-cap pairable) triangles with a neighbouring triangle
#: and pairing again, before the fallback to the midpoint split of every face.
AUTOTOPO_MATCH_MERGE_ROUNDS = 10
#: A triangle split in three (a chord on each side, 3 blocks and a 3-valent centre) is chosen only
#: after single chords: its sort key is this plus its number of crossed sides.
AUTOTOPO_TRIPLE_COST = 1000
#: ... and only for a triangle whose smallest angle is at least this (degrees): the centre of a
#: sliver lies almost on its long side, so two of its three blocks would have flat corners.
AUTOTOPO_TRIPLE_MIN_DEG = 20.0
#: The midpoint of a triangle's one crossed side (its fourth corner) is moved this fraction of the
#: way to the next midpoint of its chord, so that the corner there is not flat (180 deg).
AUTOTOPO_CHORD_PULL = 0.25
#: Laplacian smoothing of the free vertices of the block layout before dissolving
#: (mbtopo.topology.generate.smooth): sweeps, and the fraction of the way to the neighbours'
#: mean moved per sweep (a move that would make a convex block non-convex is undone).
AUTOTOPO_SMOOTH_ITERATIONS = 20
AUTOTOPO_SMOOTH_RELAX = 0.5
#: ... then this many gradient steps on the corner energy (sum of (corner - goal)^2, method
#: "corners"), each of this fraction of (shortest edge)^2 times the gradient. Measured on the
#: issue 5 cases (docs/automatic-topology.md): a step of 0.1 did better than 0.3 after
#: processing; 150 steps left 8 and 4 corners outside [30, 150] on NLR 7301 and Williams before
#: processing where 50 left 13 and 11. The Zhou & Shimada angle-based target was worse.
AUTOTOPO_SMOOTH_CORNER_ITERATIONS = 150
AUTOTOPO_SMOOTH_CORNER_STEP = 0.1
#: Valence clean-up of the block layout (mbtopo.topology.generate.cleanup): a doublet removal,
#: diamond collapse or edge swap is taken only if every new or moved block keeps its corners
#: within these (degrees, on straight sides, before smoothing). Wider than the dissolving bounds:
#: the Laplacian smoothing that follows evens the corners out.
AUTOTOPO_CLEANUP_MIN_DEG = 20.0
AUTOTOPO_CLEANUP_MAX_DEG = 160.0
#: A diamond collapse that keeps the irregularity (it moves two 3-valent vertices onto the
#: block's other two corners, one block fewer) is taken only if every changed block keeps its
#: corners within these: the processing targets' range.
AUTOTOPO_CLEANUP_NEUTRAL_MIN_DEG = 30.0
AUTOTOPO_CLEANUP_NEUTRAL_MAX_DEG = 150.0
#: Laplacian smoothings of the layout between clean-up passes (an operation blocked by the corner
#: bounds is tried again after each), stopping early when a pass changes nothing.
AUTOTOPO_CLEANUP_SMOOTH_PASSES = 3
#: Rounds of boundary recovery (splitting a missing wall or wake edge) before giving up.
AUTOTOPO_RECOVERY_ROUNDS = 30
#: O-layer (generate(o_layer=True), mbtopo.topology.generate.olayer): a ring point is offset from
#: its wall vertex by this times the mean length of the vertex's two wall sides (layer blocks
#: about half as thick as they are long) ...
AUTOTOPO_OLAYER_THICKNESS = 0.5
#: ... and by at most this times its distance to every other loop, ring and wake, so that two
#: facing rings take at most half of a gap and the blocks between them get the other half.
AUTOTOPO_OLAYER_GAP_FRACTION = 0.25
#: Before that cap, each offset is raised to at least its neighbours' less this times their
#: arclength from it along the wall, so the ring cannot pinch in where the wall sides are short:
#: behind NLR 7301's blunt bases (two sides of 0.00045) the ring point at the middle of the base
#: was 0.00022 behind it, against 0.0035-0.004 at the base corners, too thin a layer for the
#: wall-normal lines of a 1e-5 grid in a class of 38-43 cells.
AUTOTOPO_OLAYER_SLOPE = 0.5
#: With ``o_layer=True``, the ring offsets (as multiples of the rule above) with which
#: ``generate`` tries again when no layout is valid: a ring as thick as a concave part of its own
#: element leaves little room there (30P-30N's main-element flap cove: its ring offsets of up to
#: 0.043 in a cove 0.049 deep folded a block; until session 9 a wake crossing that ring had
#: halved them by chance).
AUTOTOPO_OLAYER_RETRY_SCALES = (1.0, 0.5, 0.25)

# --- sliding boundary vertices (mbtopo.process, slide_boundary=True) ---

#: A sliding boundary vertex keeps each of its two wall arcs at least this fraction of its
#: initial arclength, and comes no closer to the nearest loop feature (trailing edge, sharp
#: corner) than this fraction of its initial distance to it: vertices never pass each other or
#: a feature, and no wall curve collapses (a zero-length curve has no tangent and no cells).
PROCESS_SLIDE_MARGIN = 0.25

#: The triangles are sized this many times the target block size: the midpoint split that turns
#: them into quads halves every side, so the blocks come out at the size the rules above ask for
#: (the feature-size and turning rules). The gap rule (min_gap_blocks triangle layers) is not scaled.
AUTOTOPO_SPLIT_SIZE_FACTOR = 2.0

#: A block corner on a wall at least this open (degrees; a straight wall is 180) is "flat": the
#: wall curve there is nearly collinear with the wall-normal curve of the same corner (the
#: inner-ring blocks of an O-grid at a sharp trailing edge have 172 deg corners). The wall
#: curve then also gets the wall spacing at that end, so the corner cell's two short sides
#: match instead of one being the tangential cell length (OpenFOAM skewness ~17 on O8).
GRID_FLAT_CORNER_DEG = 150.0

# --- pipeline figures (mbtopo.pipeline) ---

#: topology.png labels every block corner with its angle only up to this many blocks: beyond,
#: the labels cover the blocks (a 700-block automatic 30P-30N layout drew 2 800 of them, 1.4 s a
#: figure, unreadable at any zoom of the PNG).
PLOT_ANGLE_LABELS_MAX_BLOCKS = 120

#: When the domain's diagonal is more than this many times that of the elements' window
#: (mbtopo.plot.elements_window), the pipeline also writes topology_near.png and
#: processed_near.png, zoomed on the elements (in a box:20 far field they are a dot).
PLOT_NEAR_VIEW_RATIO = 4.0
