# contour_grouping: default parameters of the method (Adluru et al., ICCV 2007).
# Every key is optional; a missing key takes the value shown here. Unknown keys are errors.
# Override one on the command line with `--set section.key=value`.

# Seed of every random choice (particle sampling, resampling): same seed, same result.
seed: 1

edges:                      # Sect. 1: gray-level edge image
  colour: false             # Canny on a colour frame's channels (each pixel's strongest); gray frames as before
  median_radius: 0          # median filter before Canny's smoothing: (2r+1)^2 window (pixels, 0 = none)
  blur_sigma: 1.4           # Gaussian smoothing before Canny (pixels, 0 = none)
  canny_low: null           # Canny low threshold; null = derived from the image
  canny_high: null          # Canny high threshold; null = derived from the image
  canny_high_quantile: 0.8  # derived high threshold: this quantile of the gradient at NMS maxima
  canny_low_ratio: 0.4      # derived low threshold = this * high threshold
  canny_min_high: 40.0      # derived high threshold never below this (Sobel; a step of c gray levels ~ 4c)
  edge_map_threshold: 0.12  # given edge maps (e.g. Berkeley *_edges.tif): keep strength >= this * 255
  edge_map_low_ratio: 0.5   # hysteresis: weaker pixels down to this * threshold kept if connected
  max_side: 0               # frames with a longer side than this are shrunk to it first, detections mapped back (pixels, 0 = off)

segments:                   # Sect. 1: extended EM line fitting
  min_length: 8.0           # drop segments shorter than this (pixels)
  min_chain_pixels: 8       # ignore edge chains with fewer pixels
  split_tolerance: 1.2      # split a line where its pixels stray farther (pixels, averaged over fit_window)
  em_iterations: 8          # E-step + M-step rounds per chain
  em_sigma: 1.0             # E-step: std. dev. of a pixel's distance to its line (pixels)
  merge_angle_deg: 6.0      # merge collinear neighbours closer in angle than this (degrees)
  fit_window: 5             # fits are judged on residuals averaged over this many pixels (1 = max)
  em_outlier: 3.0           # pixels farther than this from every segment are unexplained (pixels)
  min_support: 12           # EM removes segments of fewer edge pixels (and inserts none smaller)
  em_rounds: 3              # extended-EM rounds (EM, then split / merge / insert) per chain
  corner_snap: 5.0          # two segment ends meet at their lines' crossing within this (pixels)

model:                      # Sects. 1, 7: shape model
  dce_vertices: 12          # discrete curve evolution stops at this many contour vertices
  samples: 50               # N equidistant points per skeleton path (the paper: 50)
  dce_min_relevance: 0.005  # DCE also deletes, below dce_vertices, vertices less relevant than this
  ligature_ratio: 1.6       # side branch shallower than this * its junction radius ...
  ligature_area: 0.35       # ... adding less than this * radius^2 to the junction's disk: removed
  ligature_share: 0.02      # side branch adding less than this fraction of the shape's area: removed
  hole_min_fraction: 0.01   # holes smaller than this fraction of the shape's area are filled
  degenerate_disk_fraction: 0.9  # one inscribed disk covers this much of the shape: no model (disk-like)
  path_smoothing: 2         # path points smoothed over this many skeleton pixels either side
  outline_tolerance: 1.0    # outline polygon: Douglas-Peucker tolerance (pixels)
  line_max_width: 3.0       # ink nowhere thicker than this (pixels): the image is a line drawing
  join_gap: 30.0            # line drawings: open line ends closer than this (pixels) are joined
  builtin_height: 300       # built-in silhouettes are rasterised this many pixels tall

centers:                    # Sect. 4: center points
  epsilon: 4.0              # sample step along each segment (pixels)
  t_e: 2.0                  # T_e: max gap between the two projections on the bisector (pixels)
  epsilon_rel: 0.15         # pair sample step = max(epsilon, this * pair gap / 2), T_e scaled alike
  max_wedge_deg: 100.0      # segment pairs opening wider than this (degrees) do not face each other
  parallel_sin: 0.001       # |sin| of the angle below this: treated as parallel
  min_radius: 3.0           # smallest disk radius of a center point (pixels)
  index_cell: 16.0          # cell size of the grid index over center points (pixels)

smoothness:                 # Sect. 5, eq. (13)
  sigma1: 0.5               # sigma_1 of D_S, as a fraction of the disk radius
  sigma2: 0.6               # sigma_2 of A_S (radians)
  eta: 0.5                  # weight of distance vs angle (the paper: 0.5)

filter:                     # Sects. 3, 6: Rao-Blackwellized SIR particle filter
  particles: 100            # N particles per model path (the paper: 100)
  k: 10                     # K candidates per particle and step (eqs. 6-9)
  alpha: 0.05               # candidates need motion density above alpha * peak
  resample_threshold: 0.5   # resample when N_eff < this * N (eq. 10)
  motion_sigma_xy: 0.15     # motion model: position std. dev., fraction of the path's mean radius
  motion_sigma_r: 0.2       # motion model: radius std. dev., fraction of the path's mean radius
  sigma3: 0.25              # sigma_3 of eq. (14): radius fit, fraction of the path's mean radius
  miss_likelihood: 0.05     # likelihood of a step with no center point (a gap in the contour)
  max_rotation_deg: 30.0    # largest rotation of the object against the model (degrees)

detection:                  # hypotheses, scoring and non-maximum suppression
  scale_min: 0.1            # smallest object height searched, fraction of image height
  scale_max: 1.0            # largest object height searched, fraction of image height
  max_detections: 10        # kept per image and model, best first (at most walk_top, each walk being one detection; twice that with mirror)
  nms_iou: 0.5              # weaker of two overlapping detections (IoU above this) dropped
  nms_containment: 0.9      # ... and one lying within (or around) a better one by this share of its area
  box_vote_ratio: 0.85      # a kept box is the mean of the boxes it suppressed scoring >= this share of its score (1 = off)
  box_vote_iou: 0.2         # ... of those overlapping it by at least this IoU
  min_score: 0.0            # detections below this score are not reported
  starts: 32                # starts (seed hypotheses) per model and image
  seeds_per_pair: 3         # seeds per symmetric segment pair: its center points at 1/(k+1) .. k/(k+1) of their run
  seed_prefilter: 0.25      # seeds first ranked on a seed_prefilter_points outline; this share of them (at least 4 x starts) get the verification on outline_points/4 points (1 = all)
  seed_prefilter_points: 12 # points of that first, coarsest outline
  seed_nms_distance: 0.5    # of two seeds whose start disks lie closer than this * the smaller radius ...
  seed_nms_radius_ratio: 1.43  # ... with radii within this ratio (either way), only the better is kept
  verify_tolerance: 0.03    # verification: edge within this fraction of the outline's box diagonal
  orientation_tolerance_deg: 30.0  # verification: max outline/edge orientation difference (degrees)
  verify_weight: 1.0        # final score = (this * verification + (1 - this) * walk likelihood) x symmetry term
  outline_points: 200       # the model outline is resampled to this many points for verification
  parts: 1                  # verification: outline cut into this many equal arcs, each scored alone
  part_power: 1.0           # verification: power mean of the arcs' scores (1 = mean; < 1 wants all arcs)
  rarity_power: 0.3         # verification: an outline point weighs (share of outline points with its orientation)^-this, mean 1 (0 = all alike)
  strength_gamma: 0.5       # verification: a segment backs the outline by its edge strength^this
  strength_reference: 0.9   # ... strength relative to this quantile of the frame's segment strengths (0 = absolute)
  symmetry_weight: 0.65     # final score x (1 - this + this * share of the placed skeleton backed by center points; paths: geometric mean)
  overshoot_weight: 0.45    # final score x (1 - this * share of the backing segments' length running on past the outline)
  region_power: 0.1         # with a colour image: final score x (chi2 + 0.001)^this, chi2 = colour contrast of the contour's region against its surround (0 = off)
  region_ring: 0.15         # ... the surround: pixels outside the contour's region within this * box diagonal
  region_cells: 96          # ... measured on a grid of at most this many cells along the window's longer side (0 = every pixel)
  clutter_power: 1.0        # final score x (1 - clutter)^this: 1 = excess of outline support over clutter, 0 = clutter-normalised
  mirror: false             # also search each model mirrored (handle on the other side), competing in NMS
  upright_seeds: true       # each center point also seeds an upright placement, besides its axis' rotations
  vote_seeds: 24            # seeds also from this many peaks of center-point votes (Hough; 0 = none)
  vote_cell: 0.08           # vote bins: position cell, fraction of the placed model's height
  vote_scale_step: 1.2      # vote bins: ratio between neighbouring scale bins
  refine_rounds: 3          # step halvings of the local search refining a placement (0 = none)
  refine_top: 6             # only this many best hypotheses per model and image are refined
  refine_aspect: 1.15       # refinement also starts this much wider and narrower; best kept (1 = seed's aspect only)
  max_aspect: 1.25          # refined aspect a within [1/this, this] (x scaled by s*a, y by s/a)
  walk_top: 6               # the particle filter walks from this many best verified placements (each one detection)
  elastic_arcs: 8           # elastic verification: outline cut into this many arcs, each shifting to its best
  elastic_reach: 0.06       # elastic verification: largest arc shift, fraction of the box diagonal (0 = rigid)
  elastic_steps: 3          # elastic verification: shifts on a grid of 2 * this + 1 offsets per axis
  elastic_link: 4           # elastic verification: neighbouring arcs' shifts differ by at most this many steps (2 * elastic_steps or more = free)
  open_end_reach: 0.15      # from a drawing's free line ends the contour follows segments on, up to this * placed height
  contour_along: 0.6        # a segment joins the contour when this share of its length lies along the placed outline (cut to it)
  contour_walk_tolerance: 2.5  # a segment the walk grouped joins when within this many verification tolerances of the traced outline
  contour_tolerance: 1.0    # any other segment (and a hole border's) joins when within this many verification tolerances
  contour_exclusive: 0.25   # one edge per stretch: a grouped piece owning (as the nearest) less than this share of the outline points it runs alongside is dropped (0 = off)
  contour_colour_drop: 0.15  # colour frames: a grouped piece whose sides' colours separate region from surround by a mean below this is dropped (0 = off)
  contour_colour_join: 0.5  # colour frames: other segments within contour_colour_tolerance of the traced outline join when their mean separation is at least this (0 = off)
  contour_colour_tolerance: 2.0  # ... in verification tolerances
  bbox: outline_and_contour  # a detection's box holds: outline (the placed model outline and its open ends' segments), contour (the grouped segments alone), outline_and_contour
  trace_reach: 3.0          # the bent outline is traced onto the edges before grouping: points move along their normals up to this many verification tolerances (0 = off)
  trace_step: 0.125         # tracing: offsets along the normal this many tolerances apart; neighbours at most one offset apart
  trace_support: 1.5        # tracing: a point's support counts segments within this many tolerances (orientation matching)
  trace_prior: 0.01         # tracing: cost per offset step away from the bent outline (support is at most 1 per point)
  trace_colour: 1.0         # tracing a colour frame: support times (1 - w + w * how well the edge separates the outline's region's colours from its surround's) (0 = edges only)
  trace_colour_ratio: 3.0   # ... an edge separates fully when its sides' colour log-ratios (region against surround) differ by this much
  trace_colour_offset: 0.4  # ... each side read this many tolerances (and twice that) off the edge, at least 1.5 px; region and surround as region_ring / region_cells
