//! `Params`: every tunable of the method in one serde tree, loaded from `config/*.yaml`.
//!
//! Each section belongs to one stage of the pipeline and is passed down to it; no stage keeps
//! magic numbers of its own. Defaults are the values documented in `config/default.yaml`.
//! Unknown keys and out-of-range values are errors that name the key (`filter.particles`).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The whole parameter tree.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Seed of every random choice (particle sampling, resampling); same seed, same result.
    pub seed: u64,
    pub edges: EdgeParams,
    pub segments: SegmentParams,
    pub model: ModelParams,
    pub centers: CenterParams,
    pub smoothness: SmoothnessParams,
    pub filter: FilterParams,
    pub detection: DetectionParams,
}

impl Default for Params {
    fn default() -> Self {
        Params {
            seed: 1,
            edges: EdgeParams::default(),
            segments: SegmentParams::default(),
            model: ModelParams::default(),
            centers: CenterParams::default(),
            smoothness: SmoothnessParams::default(),
            filter: FilterParams::default(),
            detection: DetectionParams::default(),
        }
    }
}

/// Sect. 1: the gray-level edge image (Canny, or a given edge-strength map).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EdgeParams {
    /// Median filter before Canny's smoothing: the radius `r` of its `(2r + 1)²` window, in
    /// pixels (0 = none). It takes out texture finer than the window (foliage, a mug's print,
    /// wood grain) and keeps the steps between larger regions where they are
    /// (4 in `config/photos.yaml`, for Canny on cluttered photographs).
    pub median_radius: u32,
    /// Gaussian smoothing before Canny, in pixels (0 = none).
    pub blur_sigma: f32,
    /// Canny low threshold on gradient magnitude; `null` = derived from the image.
    pub canny_low: Option<f32>,
    /// Canny high threshold on gradient magnitude; `null` = derived from the image.
    pub canny_high: Option<f32>,
    /// Derived Canny high threshold: this quantile of the gradient magnitudes of the pixels that
    /// survive non-maximum suppression.
    pub canny_high_quantile: f32,
    /// Derived Canny low threshold, as a fraction of the high one.
    pub canny_low_ratio: f32,
    /// The derived Canny high threshold is never below this (Sobel magnitude; a clean step of
    /// `c` gray levels gives about `4 c`).
    pub canny_min_high: f32,
    /// A given edge-strength map (0..255) is thresholded at this fraction of 255.
    pub edge_map_threshold: f32,
    /// Hysteresis on a given edge map: weaker pixels down to this fraction of
    /// `edge_map_threshold` are kept where they connect to a pixel above it.
    pub edge_map_low_ratio: f32,
    /// Frames whose longer side exceeds this many pixels are shrunk to it before the front
    /// end, and their detections mapped back to the frame's pixels (0 = every frame at its
    /// own size; [`crate::grouping::downscale`]).
    pub max_side: u32,
}

impl Default for EdgeParams {
    fn default() -> Self {
        EdgeParams {
            median_radius: 0,
            blur_sigma: 1.4,
            canny_low: None,
            canny_high: None,
            canny_high_quantile: 0.8,
            canny_low_ratio: 0.4,
            canny_min_high: 40.0,
            edge_map_threshold: 0.12,
            edge_map_low_ratio: 0.5,
            max_side: 0,
        }
    }
}

/// Sect. 1: line segments fitted to edge pixels by extended EM (Latecki & Lakaemper).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SegmentParams {
    /// Segments shorter than this (pixels) are dropped.
    pub min_length: f64,
    /// Chains of fewer edge pixels than this are ignored.
    pub min_chain_pixels: usize,
    /// Split-and-merge initialisation: a chain is split where a pixel is farther than this
    /// (pixels) from the chord.
    pub split_tolerance: f64,
    /// EM iterations (E-step + M-step) per chain.
    pub em_iterations: usize,
    /// Standard deviation (pixels) of a pixel's distance to its line in the E-step.
    pub em_sigma: f64,
    /// Neighbouring segments closer in angle than this (degrees) and collinear are merged.
    pub merge_angle_deg: f64,
    /// A fit is judged by its perpendicular residuals averaged over this many consecutive
    /// pixels (1 = the plain maximum), so pixel noise does not split a straight edge.
    pub fit_window: usize,
    /// EM outlier component: a pixel farther than this (pixels) from every segment is
    /// unexplained (runs of such pixels become new segments).
    pub em_outlier: f64,
    /// Segments supported by fewer edge pixels are removed during the EM (their pixels return
    /// to the neighbouring segments); also the least run of unexplained pixels that becomes a
    /// new segment.
    pub min_support: usize,
    /// Rounds of the extended EM (EM iterations, then split / merge / insert) per chain.
    pub em_rounds: usize,
    /// Corner completion: two segment ends move to their lines' crossing when it lies within
    /// this distance (pixels) of both; 0 = off.
    pub corner_snap: f64,
}

impl Default for SegmentParams {
    fn default() -> Self {
        SegmentParams {
            min_length: 8.0,
            min_chain_pixels: 8,
            split_tolerance: 1.2,
            em_iterations: 8,
            em_sigma: 1.0,
            merge_angle_deg: 6.0,
            fit_window: 5,
            em_outlier: 3.0,
            min_support: 12,
            em_rounds: 3,
            corner_snap: 5.0,
        }
    }
}

/// Sects. 1 and 7: the shape model (DCE-pruned skeleton, paths of N points with radii).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ModelParams {
    /// DCE stops at this many contour vertices (Bai et al. 2007).
    pub dce_vertices: usize,
    /// N: equidistant sample points per skeleton path (the paper uses 50).
    pub samples: usize,
    /// DCE keeps deleting vertices, below `dce_vertices`, while the least relevance
    /// K = beta*l1*l2/(l1+l2) (lengths relative to the perimeter) is below this.
    pub dce_min_relevance: f64,
    /// A side subtree of the skeleton shallower than this times its junction's radius ...
    pub ligature_ratio: f64,
    /// ... and whose maximal disks add less than this times the junction radius squared to
    /// the junction's own disk (a rectangle's corner: 1 - pi/4) is a ligature and removed.
    pub ligature_area: f64,
    /// A side subtree adding less than this fraction of the shape's area is removed anyway.
    pub ligature_share: f64,
    /// Holes smaller than this fraction of the shape's area are filled.
    pub hole_min_fraction: f64,
    /// A shape whose largest inscribed disk covers at least this fraction of it is
    /// degenerate (disk-like: the skeleton collapses to a point) and gets no model.
    pub degenerate_disk_fraction: f64,
    /// Path points are smoothed over this many skeleton pixels either side before resampling.
    pub path_smoothing: usize,
    /// Outline polygon: Douglas-Peucker tolerance (pixels).
    pub outline_tolerance: f64,
    /// An image whose ink is nowhere thicker than this (pixels from its middle to its edge)
    /// is a line drawing (outline) rather than a filled mask.
    pub line_max_width: f64,
    /// Line drawings: open line ends closer than this (pixels) are joined.
    pub join_gap: f64,
    /// Built-in silhouettes are rasterised this many pixels tall.
    pub builtin_height: u32,
}

impl Default for ModelParams {
    fn default() -> Self {
        ModelParams {
            dce_vertices: 12,
            samples: 50,
            dce_min_relevance: 0.005,
            ligature_ratio: 1.6,
            ligature_area: 0.35,
            ligature_share: 0.02,
            hole_min_fraction: 0.01,
            degenerate_disk_fraction: 0.9,
            path_smoothing: 2,
            outline_tolerance: 1.0,
            line_max_width: 3.0,
            join_gap: 30.0,
            builtin_height: 300,
        }
    }
}

/// Sect. 4: geometric construction of center points.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CenterParams {
    /// epsilon: sample step (pixels) along each segment.
    pub epsilon: f64,
    /// T_e: largest gap e between the two projections on the bisector (pixels).
    pub t_e: f64,
    /// The sample step of a pair is `max(epsilon, epsilon_rel * gap / 2)` (gap: the pair's
    /// distance), T_e scaled alike: centers per pair do not grow with the object's size.
    pub epsilon_rel: f64,
    /// Largest opening (degrees) of the wedge between two segments that still face each
    /// other; wider wedges are corners of one contour, not two symmetric sides.
    pub max_wedge_deg: f64,
    /// Segments with |sin| of their angle below this are treated as parallel.
    pub parallel_sin: f64,
    /// Smallest disk radius (pixels) a center point may have.
    pub min_radius: f64,
    /// Cell size (pixels) of the grid index over center points.
    pub index_cell: f64,
}

impl Default for CenterParams {
    fn default() -> Self {
        CenterParams {
            epsilon: 4.0,
            t_e: 2.0,
            epsilon_rel: 0.15,
            max_wedge_deg: 100.0,
            parallel_sin: 1e-3,
            min_radius: 3.0,
            index_cell: 16.0,
        }
    }
}

/// Sect. 5, eq. (13): contour smoothness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SmoothnessParams {
    /// sigma_1: tolerance of the source-segment distance D_S, as a fraction of the radius.
    pub sigma1: f64,
    /// sigma_2: tolerance of the angular distance A_S (radians).
    pub sigma2: f64,
    /// eta: weight of the distance term against the angle term (the paper: 0.5).
    pub eta: f64,
}

impl Default for SmoothnessParams {
    fn default() -> Self {
        SmoothnessParams {
            sigma1: 0.5,
            sigma2: 0.6,
            eta: 0.5,
        }
    }
}

/// Sects. 3 and 6: the Rao-Blackwellized SIR particle filter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilterParams {
    /// N: particles per model path (the paper: 100).
    pub particles: usize,
    /// K: candidates per particle and step (eq. 6-9).
    pub k: usize,
    /// alpha: candidates must have motion density above this (relative to its peak).
    pub alpha: f64,
    /// Resample when N_eff < resample_threshold * N (eq. 10; the paper: 0.5).
    pub resample_threshold: f64,
    /// Motion model (Sect. 6): std. dev. of the position, as a fraction of the path's mean
    /// radius (scaled to the particle's scale).
    pub motion_sigma_xy: f64,
    /// Motion model: std. dev. of the radius, as a fraction of the path's mean radius.
    pub motion_sigma_r: f64,
    /// sigma_3 (eq. 14): radius fit tolerance, as a fraction of the path's mean radius.
    pub sigma3: f64,
    /// Likelihood of a step with no center point (a gap in the contour): the particle moves
    /// to the predicted point and keeps walking.
    pub miss_likelihood: f64,
    /// Largest rotation (degrees) of the object against the model that a walk accepts.
    pub max_rotation_deg: f64,
}

impl Default for FilterParams {
    fn default() -> Self {
        FilterParams {
            particles: 100,
            k: 10,
            alpha: 0.05,
            resample_threshold: 0.5,
            motion_sigma_xy: 0.15,
            motion_sigma_r: 0.2,
            sigma3: 0.25,
            miss_likelihood: 0.05,
            max_rotation_deg: 30.0,
        }
    }
}

/// Detection: starts, scale range, scoring and non-maximum suppression.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectionParams {
    /// Smallest object height searched, as a fraction of the image height.
    pub scale_min: f64,
    /// Largest object height searched, as a fraction of the image height.
    pub scale_max: f64,
    /// Detections kept per image and model, best first (each walk is one detection, so never
    /// more than `walk_top`, or twice that with `mirror`).
    pub max_detections: usize,
    /// Two detections of one model overlapping by more than this IoU: the weaker is dropped.
    pub nms_iou: f64,
    /// A detection lying within a better one (or around it) by more than this share of the
    /// smaller box's area is dropped too (1 = IoU only). On the ETHZ development split 0.9
    /// gave a mean DR@0.4 FPPI of 0.914 on seeds 1, 2 and 3 against 0.910 / 0.907 / 0.907
    /// with 0.8 (AP 0.807 against 0.804; a giraffe found whose box lay mostly within a
    /// tree's false detection; one mug fewer at 0.3 FPPI); 0.7: 0.905, 0.85: 0.910, 0.95:
    /// 0.917 / 0.914 / 0.914 with DR@0.3 down to 0.887 on seed 3, 1 (IoU only): 0.894.
    pub nms_containment: f64,
    /// Box voting (beyond the paper): a kept detection's box is the mean of its own and of
    /// the boxes it suppressed that score at least this share of its score, weighted by how
    /// far each scores above that share (1 = off: the kept box as it is).
    pub box_vote_ratio: f64,
    /// ... counting only suppressed boxes that overlap the kept one by at least this IoU.
    pub box_vote_iou: f64,
    /// Detections scoring below this are not reported.
    pub min_score: f64,
    /// Starts (seed hypotheses) per model and image.
    pub starts: usize,
    /// Seeds per symmetric segment pair: its center points at `1/(k+1), …, k/(k+1)` of
    /// their run (1 = the middle one).
    pub seeds_per_pair: usize,
    /// Coarse to fine (beyond the paper): every seed is first ranked by the support of an
    /// outline of [`seed_prefilter_points`] points, and only this share of them, best first
    /// and at least `4 × starts`, get the seeds' verification on `outline_points / 4` points
    /// (1 = every seed does; see [`crate::grouping`]'s `seeds`).
    ///
    /// [`seed_prefilter_points`]: DetectionParams::seed_prefilter_points
    pub seed_prefilter: f64,
    /// Points of the outline that ranks the seeds first (`seed_prefilter`).
    pub seed_prefilter_points: usize,
    /// Seed suppression: of two seeds whose start disks lie closer than this fraction of
    /// the smaller radius, with radii within [`seed_nms_radius_ratio`] of each other, only
    /// the better one is kept (one start per stretch of a symmetric pair).
    ///
    /// [`seed_nms_radius_ratio`]: DetectionParams::seed_nms_radius_ratio
    pub seed_nms_distance: f64,
    /// ... the radius ratio, either way (the radii `a`, `b` are alike when
    /// `1 / this <= a / b < this`).
    pub seed_nms_radius_ratio: f64,
    /// Verification: an outline point is supported by an edge within this fraction of the
    /// placed outline's box diagonal.
    pub verify_tolerance: f64,
    /// Verification: largest orientation difference (degrees) between outline and edge.
    pub orientation_tolerance_deg: f64,
    /// Weight of the verification score against the walk's likelihood in the final score.
    pub verify_weight: f64,
    /// Points the model outline is resampled to for verification.
    pub outline_points: usize,
    /// Verification: the outline is cut into this many arcs of equal length, each scored on
    /// its own (1 = the outline as one whole).
    pub parts: usize,
    /// Verification: exponent of the power mean combining the arcs' scores (1 = mean; lower
    /// values demand support all round the outline).
    pub part_power: f64,
    /// Verification: each outline point weighs `(share of the outline's points with its
    /// orientation)^−this`, normalised to mean 1 (0 = all points alike), so that the long
    /// straight sides a rectangle or a shelf also has do not carry the score alone.
    pub rarity_power: f64,
    /// Verification: each segment backs the outline in proportion to its edge strength to
    /// this power (0 = every segment alike).
    pub strength_gamma: f64,
    /// Verification: the strengths are relative to the frame's strong edges — this quantile
    /// of its segments' strengths counts as full strength (0 = absolute strengths).
    pub strength_reference: f64,
    /// The final score is the verification-and-walk score times `1 − w + w·symmetry`,
    /// `symmetry` being how much of the placed skeleton center points back, the geometric
    /// mean over its paths (0 = ignored).
    pub symmetry_weight: f64,
    /// Final score times `1 − this × overshoot`, the share of the backing segments' length
    /// that runs on past the outline (`verify::overshoot`; 0 = off). On the ETHZ development
    /// split (2026-12-20, seeds 1 / 2 / 3), 0.25 -> 0.45 raised the mean DR@0.3 FPPI from
    /// 0.896 / 0.896 / 0.893 to 0.909 / 0.909 / 0.909 and AP from 0.807 to 0.813, the DR@0.4
    /// unchanged at 0.914 (a bottle, a giraffe and a mug more at 0.3 FPPI); 0.35: 0.901,
    /// 0.55: 0.902, 0.65: 0.899 and DR@0.4 0.910.
    pub overshoot_weight: f64,
    /// Final score times `(χ² + 0.001)^this`, `χ²` the colour contrast of the region the
    /// grouped contour encloses against its surround ([`crate::grouping::region`]), when the
    /// frame's colour image is given (`eval`, `detect --image`, and the node and `replay` for
    /// colour frames; 0 = off). An object's
    /// contour separates two regions, clutter's mostly runs through one.
    pub region_power: f64,
    /// The surround of [`Self::region_power`]'s contrast: the pixels outside the contour's
    /// region within this share of its box diagonal.
    pub region_ring: f64,
    /// [`Self::region_power`]'s contrast is measured on a grid of at most this many cells
    /// along the longer side of the contour's window, one pixel sampled per cell (0 = every
    /// pixel). On the ETHZ development split (2026-12-22), 96 gives the detections of every
    /// pixel (mean DR 0.914, AP 0.832) at a tenth of the cost (0.4% of the eval's profile
    /// against 3.7%); 48 loses a mug at 0.3 FPPI.
    pub region_cells: usize,
    /// Final score times `(1 − clutter)^this`: the verification's clutter-normalised score
    /// `(s − c) / (1 − c)` becomes the excess of support over clutter `s − c` at 1, stays
    /// normalised at 0.
    pub clutter_power: f64,
    /// Also search each model seen from its other side ([`crate::model::ShapeModel::mirrored`]):
    /// its hypotheses compete with the model's own in non-maximum suppression.
    pub mirror: bool,
    /// Each center point also seeds an upright placement (rotation 0), besides the
    /// rotations its axis implies: a round part's axis (an apple's body) says little about
    /// the object's rotation, and a camera mostly sees objects upright.
    pub upright_seeds: bool,
    /// Seeds also taken from the strongest placements the center points vote for
    /// (generalised Hough transform over the skeleton paths; 0 = none).
    pub vote_seeds: usize,
    /// Vote bins: position cell as a fraction of the placed model's height.
    pub vote_cell: f64,
    /// Vote bins: ratio between neighbouring scale bins (above 1).
    pub vote_scale_step: f64,
    /// Halvings of the step of the local search that refines a placement (0 = none).
    pub refine_rounds: usize,
    /// Only this many best hypotheses per model and image are refined.
    pub refine_top: usize,
    /// The local search also starts from this much wider and this much narrower an aspect
    /// than the seed's, the best of the three kept (1 = from the seed's aspect only).
    pub refine_aspect: f64,
    /// Largest aspect of a refined placement (x scaled by `s a`, y by `s / a`), and `1 /
    /// this` the smallest: the width/height ratio may change by up to this squared.
    pub max_aspect: f64,
    /// The particle filter walks from this many best verified placements per model and
    /// image (after non-maximum suppression); each walk is one detection. 6, as many as are
    /// refined (`refine_top`): on the ETHZ development split, 10 walks gave the same
    /// detection rates on seeds 1, 2 and 3 (AP 0.805 against 0.804) at 1.6 times the walks'
    /// time.
    pub walk_top: usize,
    /// Elastic verification of the walked hypotheses: the outline is cut into this many
    /// arcs, each shifting to where the edges back it best (`elastic::elastic_fit`).
    pub elastic_arcs: usize,
    /// Elastic verification: largest shift of an arc along x or y, fraction of the
    /// outline's box diagonal (0 = rigid verification only).
    pub elastic_reach: f64,
    /// Elastic verification: shifts on a grid of `2 * this + 1` offsets per axis. 3 (steps
    /// of a third of the reach) with `elastic_link` 4: on the ETHZ development split, the
    /// mean DR@0.4 FPPI 0.910 / 0.907 / 0.907 on seeds 1 / 2 / 3 against 0.906 / 0.903 /
    /// 0.903 with 2 steps (arcs then free), one more mug found on each; with 3 steps and
    /// the arcs free (`elastic_link` 6), 0.910 / 0.904.
    pub elastic_steps: usize,
    /// Elastic verification: neighbouring arcs' shifts differ by at most this many grid
    /// steps per axis (`2 * elastic_steps` or more: every arc free). 4 of the 6 that 3
    /// steps allow: an outline bends, its neighbouring arcs do not part by the full reach
    /// both ways.
    pub elastic_link: usize,
    /// Where a line drawing stops short of closing the object (its free line ends), the
    /// grouped contour follows the image's segments on for up to this fraction of the
    /// placed model's height, and the box takes them in (0 = never).
    pub open_end_reach: f64,
    /// Sect. 3, step 4: a segment joins the grouped contour when its samples along the
    /// placed outline (within the tolerance, orientation matching) run over at least this
    /// share of its length; it joins cut to that run (1 = only wholly along).
    pub contour_along: f64,
    /// Sect. 3, step 4: a segment the walk grouped lies along the (traced) outline when
    /// within this many verification tolerances of it; the walk's pairs are symmetric
    /// evidence already, so they may lie farther than the other segments. (On the ETHZ
    /// development split, traced, before `contour_exclusive`: 1.5, 2 and 2.5 give boundary
    /// precision / recall 0.803 / 0.705, 0.787 / 0.721 and 0.774 / 0.735, the same
    /// detection rates; with it at 0.25, 2 and 2.5 give 0.823 / 0.705 and 0.820 / 0.712.)
    pub contour_walk_tolerance: f64,
    /// A segment the walk did not group joins the contour when within this many
    /// verification tolerances of the (traced) outline, and a hole's border (1.25: 0.775 /
    /// 0.732).
    pub contour_tolerance: f64,
    /// One edge per stretch of the outline: each traced outline point is owned by the
    /// nearest grouped piece running alongside it (the point projects inside the piece,
    /// within the larger of the two contour tolerances); a piece owning less than this
    /// share of the points it runs alongside is dropped, as a second edge shadowed by a
    /// nearer one (a label's or a reflection's edge just inside a bottle's side). 0 = off.
    /// ETHZ development split (2026-12-21), the same detection rates throughout: boundary
    /// precision / recall 0.820 / 0.712 (with `contour_walk_tolerance` 2.5) against 0.787 /
    /// 0.721 off (walk tolerance 2.0); at walk tolerance 2.0, 0.1: 0.818 / 0.710, 0.25: 0.823
    /// / 0.705, 0.5: 0.827 / 0.687. The tolerances alone slide along a lower curve (walk
    /// tolerance 1.5 without it: 0.803 / 0.705).
    pub contour_exclusive: f64,
    /// On a colour frame, a grouped piece (the walk's or another) whose two sides' colours
    /// separate the bent outline's region from its surround by a mean below this
    /// ([`crate::grouping::region::ColourModel::mean_separation`]) is dropped: a label's or a
    /// shadow's edge, with one colour on both sides. 0 = off. With `contour_colour_join`
    /// 0.5: boundary P / R 0.833 / 0.727 on the ETHZ development split against 0.830 /
    /// 0.718 (0.1: 0.830 / 0.729; 0.2 without the join: 0.841 / 0.709, mean DR@0.4 0.910).
    pub contour_colour_drop: f64,
    /// On a colour frame, the image's other segments within `contour_colour_tolerance`
    /// verification tolerances of the traced outline (rather than `contour_tolerance`) join
    /// the contour when their mean separation is at least this. 0 = off. Seeds 2 and 3 (with
    /// `contour_colour_drop` 0.15): 0.829 / 0.726 and 0.830 / 0.727 against 0.824 / 0.717
    /// and 0.825 / 0.719, the mean DR@0.4 a giraffe fewer and a giraffe more.
    pub contour_colour_join: f64,
    /// See `contour_colour_join`. 2 (1.5 and 2.5 with the join at 0.5 and 0.6: 0.829 /
    /// 0.724 and 0.829 / 0.732).
    pub contour_colour_tolerance: f64,
    /// What a detection's box encloses ([`BoxFrom`]).
    pub bbox: BoxFrom,
    /// The bent outline is traced onto the image's edges before its segments are grouped
    /// ([`crate::grouping::trace`]): each point may move along its normal by up to this
    /// many verification tolerances (0 = not traced). 3: boundary precision / recall 0.787
    /// / 0.721 on the ETHZ development split against 0.782 / 0.710 untraced, the same
    /// detection rates (2 and 4: 0.785 / 0.722 and 0.782 / 0.722, with offsets a quarter
    /// tolerance apart and a support radius of half a tolerance).
    pub trace_reach: f64,
    /// Tracing: the offsets along the normal are this many tolerances apart; neighbouring
    /// points move by at most one offset apart, so this also bounds how steeply the trace
    /// leaves the outline. 0.125 rather than 0.25 (0.787 / 0.726 on ETHZ): with the steeper
    /// trace, clutter beside a faded arc of a synthetic bottle joined its contour
    /// (precision 1.00 to 0.83 in one scene of `tests/engine_synth.rs`).
    pub trace_step: f64,
    /// Tracing: a point's support at an offset counts the segments within this many
    /// tolerances of it (orientation matching). 1.5 with `trace_colour` (boundary P / R
    /// 0.830 / 0.718 on ETHZ, 1.25 and 2: 0.830 / 0.718 and 0.831 / 0.718); without colours
    /// 1 and 1.5 give 0.820 / 0.712 and 0.820 / 0.714.
    pub trace_support: f64,
    /// Tracing: the cost of each offset step away from the bent outline, against a
    /// support of at most 1 per point (so that where no edge backs it the trace stays).
    pub trace_prior: f64,
    /// Tracing on a colour frame: how much a point's support at an offset depends on how
    /// well an edge there separates the colours of the bent outline's region from those of
    /// its surround ([`crate::grouping::region::ColourModel`]); the support is multiplied by
    /// `1 − w + w · separation`. 0 = off; gray frames and edge maps alone are traced by the
    /// edges only. 1: boundary P / R 0.830 / 0.718 against 0.820 / 0.714 at the same
    /// `trace_support` (ETHZ development split, the same detection rates; seeds 2 and 3
    /// alike), for about 1.6 ms more a pair.
    pub trace_colour: f64,
    /// Tracing on a colour frame: the difference of the two sides' colour log-ratios
    /// (inside against surround) at which an edge counts as fully separating.
    pub trace_colour_ratio: f64,
    /// Tracing on a colour frame: each side's colours are read this many tolerances (and
    /// twice that) off the edge, at least 1.5 px.
    pub trace_colour_offset: f64,
}

/// What a detection's box encloses (`detection.bbox`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoxFrom {
    /// The placed (refined, elastically bent) model outline, and the segments the contour
    /// follows on from a drawing's free line ends.
    Outline,
    /// The grouped contour's segments alone (a partial contour undershoots the object).
    Contour,
    /// Both (the default): the outline's box grown to hold every grouped segment, so that
    /// a part the rigid outline cannot reach (a giraffe's neck or legs bent otherwise than
    /// drawn, which the walk and the contour follow) is inside the box.
    OutlineAndContour,
}

impl Default for DetectionParams {
    fn default() -> Self {
        DetectionParams {
            scale_min: 0.1,
            scale_max: 1.0,
            max_detections: 10,
            nms_iou: 0.5,
            nms_containment: 0.9,
            box_vote_ratio: 0.85,
            box_vote_iou: 0.2,
            min_score: 0.0,
            starts: 32,
            seeds_per_pair: 3,
            seed_prefilter: 0.25,
            seed_prefilter_points: 12,
            seed_nms_distance: 0.5,
            seed_nms_radius_ratio: 1.43,
            verify_tolerance: 0.03,
            orientation_tolerance_deg: 30.0,
            verify_weight: 1.0,
            outline_points: 200,
            parts: 1,
            part_power: 1.0,
            rarity_power: 0.3,
            strength_gamma: 0.5,
            strength_reference: 0.9,
            symmetry_weight: 0.65,
            overshoot_weight: 0.45,
            region_power: 0.1,
            region_ring: 0.15,
            region_cells: 96,
            clutter_power: 1.0,
            mirror: false,
            upright_seeds: true,
            vote_seeds: 24,
            vote_cell: 0.08,
            vote_scale_step: 1.2,
            refine_rounds: 3,
            refine_top: 6,
            refine_aspect: 1.15,
            max_aspect: 1.25,
            walk_top: 6,
            elastic_arcs: 8,
            elastic_reach: 0.06,
            elastic_steps: 3,
            elastic_link: 4,
            open_end_reach: 0.15,
            contour_along: 0.6,
            contour_walk_tolerance: 2.5,
            contour_tolerance: 1.0,
            contour_exclusive: 0.25,
            contour_colour_drop: 0.15,
            contour_colour_join: 0.5,
            contour_colour_tolerance: 2.0,
            bbox: BoxFrom::OutlineAndContour,
            trace_reach: 3.0,
            trace_step: 0.125,
            trace_support: 1.5,
            trace_prior: 0.01,
            trace_colour: 1.0,
            trace_colour_ratio: 3.0,
            trace_colour_offset: 0.4,
        }
    }
}

/// Collects range checks; the first failure becomes an [`Error::Param`] naming the key.
pub struct Checker {
    errors: Vec<Error>,
}

impl Checker {
    fn check(&mut self, key: &str, ok: bool, reason: impl FnOnce() -> String) {
        if !ok {
            self.errors.push(Error::param(key, reason()));
        }
    }

    /// `value > 0` and finite.
    pub fn positive(&mut self, key: &str, value: f64) {
        self.check(key, value.is_finite() && value > 0.0, || {
            format!("must be a positive number, got {value}")
        });
    }

    /// `value >= 0` and finite.
    pub fn non_negative(&mut self, key: &str, value: f64) {
        self.check(key, value.is_finite() && value >= 0.0, || {
            format!("must be zero or positive, got {value}")
        });
    }

    /// `lo <= value <= hi`.
    pub fn within(&mut self, key: &str, value: f64, lo: f64, hi: f64) {
        self.check(key, value.is_finite() && (lo..=hi).contains(&value), || {
            format!("must lie in [{lo}, {hi}], got {value}")
        });
    }

    /// `value >= min` for counts.
    pub fn at_least(&mut self, key: &str, value: usize, min: usize) {
        self.check(key, value >= min, || {
            format!("must be at least {min}, got {value}")
        });
    }

    /// An arbitrary condition.
    pub fn holds(&mut self, key: &str, ok: bool, reason: &str) {
        self.check(key, ok, || reason.to_string());
    }
}

impl Params {
    /// Reads and validates a YAML file.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_yaml(&text)
    }

    /// Parses and validates YAML text; missing keys take their defaults.
    pub fn from_yaml(text: &str) -> Result<Self> {
        let value: serde_norway::Value = if text.trim().is_empty() {
            serde_norway::Value::Mapping(Default::default())
        } else {
            serde_norway::from_str(text).map_err(|e| Error::param("<root>", e.to_string()))?
        };
        Self::from_value(value)
    }

    /// Applies `key.path=value` overrides (the value is parsed as YAML) on top of YAML text.
    pub fn from_yaml_with_overrides(text: &str, overrides: &[String]) -> Result<Self> {
        let mut value: serde_norway::Value = if text.trim().is_empty() {
            serde_norway::Value::Mapping(Default::default())
        } else {
            serde_norway::from_str(text).map_err(|e| Error::param("<root>", e.to_string()))?
        };
        for item in overrides {
            let (key, raw) = item.split_once('=').ok_or_else(|| {
                Error::param(item.as_str(), "an override is written key.path=value")
            })?;
            let parsed: serde_norway::Value = serde_norway::from_str(raw)
                .map_err(|e| Error::param(key, format!("value `{raw}` is not YAML: {e}")))?;
            set_path(&mut value, key, parsed)?;
        }
        Self::from_value(value)
    }

    fn from_value(value: serde_norway::Value) -> Result<Self> {
        let params: Params = serde_path_to_error::deserialize(value).map_err(|e| {
            let path = e.path().to_string();
            let key = if path == "." {
                "<root>".to_string()
            } else {
                path
            };
            Error::param(key, e.into_inner().to_string())
        })?;
        params.validate()?;
        Ok(params)
    }

    /// Checks every range; the error names the first offending key.
    pub fn validate(&self) -> Result<()> {
        let mut c = Checker { errors: Vec::new() };
        let e = &self.edges;
        c.within("edges.median_radius", e.median_radius as f64, 0.0, 64.0);
        c.non_negative("edges.blur_sigma", e.blur_sigma as f64);
        if let Some(v) = e.canny_low {
            c.non_negative("edges.canny_low", v as f64);
        }
        if let Some(v) = e.canny_high {
            c.positive("edges.canny_high", v as f64);
            if let Some(lo) = e.canny_low {
                c.holds(
                    "edges.canny_high",
                    v >= lo,
                    "must not be below edges.canny_low",
                );
            }
        }
        c.within(
            "edges.edge_map_threshold",
            e.edge_map_threshold as f64,
            0.0,
            1.0,
        );
        c.within(
            "edges.canny_high_quantile",
            e.canny_high_quantile as f64,
            0.0,
            1.0,
        );
        c.within("edges.canny_low_ratio", e.canny_low_ratio as f64, 0.0, 1.0);
        c.non_negative("edges.canny_min_high", e.canny_min_high as f64);
        c.within(
            "edges.edge_map_low_ratio",
            e.edge_map_low_ratio as f64,
            0.0,
            1.0,
        );
        c.holds(
            "edges.max_side",
            e.max_side == 0 || e.max_side >= 32,
            "must be 0 (every frame at its own size) or at least 32 pixels",
        );
        let s = &self.segments;
        c.non_negative("segments.min_length", s.min_length);
        c.at_least("segments.min_chain_pixels", s.min_chain_pixels, 2);
        c.positive("segments.split_tolerance", s.split_tolerance);
        c.positive("segments.em_sigma", s.em_sigma);
        c.within("segments.merge_angle_deg", s.merge_angle_deg, 0.0, 90.0);
        c.at_least("segments.fit_window", s.fit_window, 1);
        c.positive("segments.em_outlier", s.em_outlier);
        c.at_least("segments.em_rounds", s.em_rounds, 1);
        c.at_least("segments.min_support", s.min_support, 2);
        c.non_negative("segments.corner_snap", s.corner_snap);
        let m = &self.model;
        c.at_least("model.dce_vertices", m.dce_vertices, 3);
        c.at_least("model.samples", m.samples, 2);
        c.non_negative("model.dce_min_relevance", m.dce_min_relevance);
        c.non_negative("model.ligature_ratio", m.ligature_ratio);
        c.non_negative("model.ligature_area", m.ligature_area);
        c.within("model.ligature_share", m.ligature_share, 0.0, 1.0);
        c.within("model.hole_min_fraction", m.hole_min_fraction, 0.0, 1.0);
        c.within(
            "model.degenerate_disk_fraction",
            m.degenerate_disk_fraction,
            0.0,
            1.0,
        );
        c.positive("model.outline_tolerance", m.outline_tolerance);
        c.positive("model.line_max_width", m.line_max_width);
        c.non_negative("model.join_gap", m.join_gap);
        c.at_least("model.builtin_height", m.builtin_height as usize, 16);
        let ce = &self.centers;
        c.positive("centers.epsilon", ce.epsilon);
        c.non_negative("centers.t_e", ce.t_e);
        c.non_negative("centers.epsilon_rel", ce.epsilon_rel);
        c.within("centers.max_wedge_deg", ce.max_wedge_deg, 0.0, 180.0);
        c.within("centers.parallel_sin", ce.parallel_sin, 0.0, 1.0);
        c.non_negative("centers.min_radius", ce.min_radius);
        c.positive("centers.index_cell", ce.index_cell);
        let sm = &self.smoothness;
        c.positive("smoothness.sigma1", sm.sigma1);
        c.positive("smoothness.sigma2", sm.sigma2);
        c.within("smoothness.eta", sm.eta, 0.0, 1.0);
        let f = &self.filter;
        c.at_least("filter.particles", f.particles, 1);
        c.at_least("filter.k", f.k, 1);
        c.within("filter.alpha", f.alpha, 0.0, 1.0);
        c.within("filter.resample_threshold", f.resample_threshold, 0.0, 1.0);
        c.positive("filter.motion_sigma_xy", f.motion_sigma_xy);
        c.positive("filter.motion_sigma_r", f.motion_sigma_r);
        c.positive("filter.sigma3", f.sigma3);
        c.within("filter.miss_likelihood", f.miss_likelihood, 0.0, 1.0);
        c.within("filter.max_rotation_deg", f.max_rotation_deg, 0.0, 180.0);
        let d = &self.detection;
        c.positive("detection.scale_min", d.scale_min);
        c.positive("detection.scale_max", d.scale_max);
        c.holds(
            "detection.scale_max",
            d.scale_max >= d.scale_min,
            "must not be below detection.scale_min",
        );
        c.at_least("detection.max_detections", d.max_detections, 1);
        c.within("detection.nms_iou", d.nms_iou, 0.0, 1.0);
        c.within("detection.nms_containment", d.nms_containment, 0.0, 1.0);
        c.within("detection.box_vote_ratio", d.box_vote_ratio, 0.0, 1.0);
        c.within("detection.box_vote_iou", d.box_vote_iou, 0.0, 1.0);
        c.at_least("detection.starts", d.starts, 1);
        c.at_least("detection.walk_top", d.walk_top, 1);
        c.at_least("detection.elastic_arcs", d.elastic_arcs, 1);
        c.non_negative("detection.elastic_reach", d.elastic_reach);
        c.non_negative("detection.rarity_power", d.rarity_power);
        c.at_least("detection.elastic_steps", d.elastic_steps, 1);
        c.non_negative("detection.open_end_reach", d.open_end_reach);
        c.holds(
            "detection.contour_along",
            d.contour_along > 0.0 && d.contour_along <= 1.0,
            "must lie in (0, 1]: a share of the segment's length",
        );
        c.positive("detection.contour_walk_tolerance", d.contour_walk_tolerance);
        c.positive("detection.contour_tolerance", d.contour_tolerance);
        c.within("detection.contour_exclusive", d.contour_exclusive, 0.0, 1.0);
        c.within(
            "detection.contour_colour_drop",
            d.contour_colour_drop,
            0.0,
            1.0,
        );
        c.within(
            "detection.contour_colour_join",
            d.contour_colour_join,
            0.0,
            1.0,
        );
        c.positive(
            "detection.contour_colour_tolerance",
            d.contour_colour_tolerance,
        );
        c.non_negative("detection.trace_reach", d.trace_reach);
        c.positive("detection.trace_step", d.trace_step);
        c.positive("detection.trace_support", d.trace_support);
        c.non_negative("detection.trace_prior", d.trace_prior);
        c.within("detection.trace_colour", d.trace_colour, 0.0, 1.0);
        c.positive("detection.trace_colour_ratio", d.trace_colour_ratio);
        c.positive("detection.trace_colour_offset", d.trace_colour_offset);
        c.within("detection.refine_aspect", d.refine_aspect, 1.0, 2.0);
        c.within("detection.max_aspect", d.max_aspect, 1.0, 4.0);
        c.positive("detection.verify_tolerance", d.verify_tolerance);
        c.within(
            "detection.orientation_tolerance_deg",
            d.orientation_tolerance_deg,
            0.0,
            90.0,
        );
        c.within("detection.verify_weight", d.verify_weight, 0.0, 1.0);
        c.at_least("detection.outline_points", d.outline_points, 8);
        c.at_least("detection.seeds_per_pair", d.seeds_per_pair, 1);
        c.holds(
            "detection.seed_prefilter",
            d.seed_prefilter > 0.0 && d.seed_prefilter <= 1.0,
            "must be in (0, 1]",
        );
        c.at_least(
            "detection.seed_prefilter_points",
            d.seed_prefilter_points,
            4,
        );
        c.positive("detection.seed_nms_distance", d.seed_nms_distance);
        c.holds(
            "detection.seed_nms_radius_ratio",
            d.seed_nms_radius_ratio.is_finite() && d.seed_nms_radius_ratio > 1.0,
            "must be above 1",
        );
        c.at_least("detection.parts", d.parts, 1);
        c.positive("detection.vote_cell", d.vote_cell);
        c.within("detection.symmetry_weight", d.symmetry_weight, 0.0, 1.0);
        c.within("detection.overshoot_weight", d.overshoot_weight, 0.0, 1.0);
        c.within("detection.region_power", d.region_power, 0.0, 4.0);
        c.positive("detection.region_ring", d.region_ring);
        c.non_negative("detection.clutter_power", d.clutter_power);
        c.within("detection.strength_gamma", d.strength_gamma, 0.0, 4.0);
        c.within(
            "detection.strength_reference",
            d.strength_reference,
            0.0,
            1.0,
        );
        c.holds(
            "detection.vote_scale_step",
            d.vote_scale_step > 1.0,
            "must be above 1",
        );
        c.holds(
            "detection.parts",
            d.parts <= d.outline_points,
            "must not exceed detection.outline_points",
        );
        c.holds(
            "detection.part_power",
            d.part_power > 0.0 && d.part_power <= 1.0,
            "must be in (0, 1]",
        );
        match c.errors.into_iter().next() {
            Some(err) => Err(err),
            None => Ok(()),
        }
    }
}

/// Sets `a.b.c` in a YAML mapping tree, creating intermediate mappings.
fn set_path(root: &mut serde_norway::Value, key: &str, value: serde_norway::Value) -> Result<()> {
    let mut node = root;
    let parts: Vec<&str> = key.split('.').collect();
    for (i, part) in parts.iter().enumerate() {
        let map = node
            .as_mapping_mut()
            .ok_or_else(|| Error::param(key, format!("`{part}` is not inside a section")))?;
        let k = serde_norway::Value::String(part.to_string());
        if i + 1 == parts.len() {
            map.insert(k, value);
            return Ok(());
        }
        node = map
            .entry(k)
            .or_insert_with(|| serde_norway::Value::Mapping(Default::default()));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate() {
        Params::default().validate().unwrap();
    }

    #[test]
    fn shipped_default_yaml_equals_code_defaults() {
        let text = include_str!("../config/default.yaml");
        assert_eq!(Params::from_yaml(text).unwrap(), Params::default());
        // ... and documents every key the code has.
        fn keys(v: &serde_norway::Value, at: &str, out: &mut Vec<String>) {
            if let serde_norway::Value::Mapping(m) = v {
                for (k, v) in m {
                    let k = format!("{at}{}", k.as_str().unwrap_or("?"));
                    out.push(k.clone());
                    keys(v, &format!("{k}."), out);
                }
            }
        }
        let (mut file, mut code) = (Vec::new(), Vec::new());
        keys(&serde_norway::from_str(text).unwrap(), "", &mut file);
        keys(
            &serde_norway::to_value(Params::default()).unwrap(),
            "",
            &mut code,
        );
        file.sort();
        code.sort();
        assert_eq!(file, code);
    }

    #[test]
    fn shipped_fast_preset_changes_only_the_particles_and_vote_seeds() {
        let fast = Params::from_yaml(include_str!("../config/fast.yaml")).unwrap();
        let mut expected = Params::default();
        expected.filter.particles = 50;
        expected.detection.vote_seeds = 0;
        assert_eq!(fast, expected);
    }

    #[test]
    fn shipped_photos_preset_changes_only_the_filtering_before_canny() {
        let photos = Params::from_yaml(include_str!("../config/photos.yaml")).unwrap();
        let mut expected = Params::default();
        expected.edges.median_radius = 4;
        expected.edges.canny_high_quantile = 0.7;
        assert_eq!(photos, expected);
    }

    #[test]
    fn unknown_key_is_named() {
        let err = Params::from_yaml("filter:\n  partcles: 5\n").unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("partcles"), "{msg}");
        assert!(msg.contains("filter"), "{msg}");
    }

    #[test]
    fn negative_sigma_is_named() {
        let err = Params::from_yaml("smoothness:\n  sigma1: -1\n").unwrap_err();
        assert!(err.to_string().contains("smoothness.sigma1"), "{err}");
    }

    #[test]
    fn a_seed_prefilter_share_outside_0_to_1_is_named() {
        for v in ["0", "1.5", "-0.25", ".nan"] {
            let yaml = format!("detection:\n  seed_prefilter: {v}\n");
            let err = Params::from_yaml(&yaml).unwrap_err();
            assert!(
                err.to_string().contains("detection.seed_prefilter"),
                "{v}: {err}"
            );
        }
        assert!(Params::from_yaml("detection:\n  seed_prefilter: 1\n").is_ok());
    }

    #[test]
    fn a_max_side_below_32_pixels_is_named_and_0_turns_it_off() {
        for v in ["1", "31"] {
            let err = Params::from_yaml(&format!("edges:\n  max_side: {v}\n")).unwrap_err();
            assert!(err.to_string().contains("edges.max_side"), "{v}: {err}");
        }
        assert!(Params::from_yaml("edges:\n  max_side: -640\n").is_err());
        for v in ["0", "32", "640"] {
            assert!(
                Params::from_yaml(&format!("edges:\n  max_side: {v}\n")).is_ok(),
                "{v}"
            );
        }
    }

    #[test]
    fn zero_particles_is_named() {
        let err = Params::from_yaml("filter:\n  particles: 0\n").unwrap_err();
        assert!(err.to_string().contains("filter.particles"), "{err}");
    }

    #[test]
    fn a_seed_radius_window_of_one_is_named() {
        // A ratio of 1 would leave the window `[1, 1)` empty: radii never alike.
        let err = Params::from_yaml("detection:\n  seed_nms_radius_ratio: 1.0\n").unwrap_err();
        assert!(
            err.to_string().contains("detection.seed_nms_radius_ratio"),
            "{err}"
        );
    }

    #[test]
    fn wrong_type_is_named() {
        let err = Params::from_yaml("filter:\n  particles: many\n").unwrap_err();
        assert!(err.to_string().contains("filter.particles"), "{err}");
    }

    #[test]
    fn overrides_apply_and_are_checked() {
        let p = Params::from_yaml_with_overrides("", &["filter.particles=7".into()]).unwrap();
        assert_eq!(p.filter.particles, 7);
        let err = Params::from_yaml_with_overrides("", &["filter.k=0".into()]).unwrap_err();
        assert!(err.to_string().contains("filter.k"), "{err}");
        let err = Params::from_yaml_with_overrides("", &["nosuch.key=1".into()]).unwrap_err();
        assert!(err.to_string().contains("nosuch"), "{err}");
    }
}
