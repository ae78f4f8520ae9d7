//! The detection section of the parameter tree: starts, the scale range, verification and
//! scoring, non-maximum suppression and the grouped contour.

use serde::{Deserialize, Serialize};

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
