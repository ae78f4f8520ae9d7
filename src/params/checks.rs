//! Range checks of the parameter tree: each section checks its own keys, and the first
//! failure becomes an [`Error::Param`] naming the key (`filter.particles`).

use super::{
    CenterParams, DetectionParams, EdgeParams, FilterParams, ModelParams, Params, SegmentParams,
    SmoothnessParams,
};
use crate::error::{Error, Result};

impl Params {
    /// Checks every range; the error names the first offending key.
    pub fn validate(&self) -> Result<()> {
        let mut c = Checker { errors: Vec::new() };
        self.edges.check(&mut c);
        self.segments.check(&mut c);
        self.model.check(&mut c);
        self.centers.check(&mut c);
        self.smoothness.check(&mut c);
        self.filter.check(&mut c);
        self.detection.check(&mut c);
        match c.errors.into_iter().next() {
            Some(err) => Err(err),
            None => Ok(()),
        }
    }
}

/// Collects range checks; the first failure becomes an [`Error::Param`] naming the key.
struct Checker {
    errors: Vec<Error>,
}

impl Checker {
    fn check(&mut self, key: &str, ok: bool, reason: impl FnOnce() -> String) {
        if !ok {
            self.errors.push(Error::param(key, reason()));
        }
    }

    /// `value > 0` and finite.
    fn positive(&mut self, key: &str, value: f64) {
        self.check(key, value.is_finite() && value > 0.0, || {
            format!("must be a positive number, got {value}")
        });
    }

    /// `value >= 0` and finite.
    fn non_negative(&mut self, key: &str, value: f64) {
        self.check(key, value.is_finite() && value >= 0.0, || {
            format!("must be zero or positive, got {value}")
        });
    }

    /// `lo <= value <= hi`.
    fn within(&mut self, key: &str, value: f64, lo: f64, hi: f64) {
        self.check(key, value.is_finite() && (lo..=hi).contains(&value), || {
            format!("must lie in [{lo}, {hi}], got {value}")
        });
    }

    /// `0 <= value <= 1`: a share, a quantile or a weight.
    fn share(&mut self, key: &str, value: f64) {
        self.within(key, value, 0.0, 1.0);
    }

    /// `value >= min` for counts.
    fn at_least(&mut self, key: &str, value: usize, min: usize) {
        self.check(key, value >= min, || {
            format!("must be at least {min}, got {value}")
        });
    }

    /// An arbitrary condition.
    fn holds(&mut self, key: &str, ok: bool, reason: &str) {
        self.check(key, ok, || reason.to_string());
    }
}

impl EdgeParams {
    /// Sect. 1, the edge image: each key's range.
    fn check(&self, c: &mut Checker) {
        let e = self;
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
        c.share("edges.edge_map_threshold", e.edge_map_threshold as f64);
        c.share("edges.canny_high_quantile", e.canny_high_quantile as f64);
        c.share("edges.canny_low_ratio", e.canny_low_ratio as f64);
        c.non_negative("edges.canny_min_high", e.canny_min_high as f64);
        c.share("edges.edge_map_low_ratio", e.edge_map_low_ratio as f64);
        c.holds(
            "edges.max_side",
            e.max_side == 0 || e.max_side >= 32,
            "must be 0 (every frame at its own size) or at least 32 pixels",
        );
    }
}

impl SegmentParams {
    /// Sect. 1, the line segments: each key's range.
    fn check(&self, c: &mut Checker) {
        let s = self;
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
    }
}

impl ModelParams {
    /// Sects. 1, 7, the shape model: each key's range.
    fn check(&self, c: &mut Checker) {
        let m = self;
        c.at_least("model.dce_vertices", m.dce_vertices, 3);
        c.at_least("model.samples", m.samples, 2);
        c.non_negative("model.dce_min_relevance", m.dce_min_relevance);
        c.non_negative("model.ligature_ratio", m.ligature_ratio);
        c.non_negative("model.ligature_area", m.ligature_area);
        c.share("model.ligature_share", m.ligature_share);
        c.share("model.hole_min_fraction", m.hole_min_fraction);
        c.share("model.degenerate_disk_fraction", m.degenerate_disk_fraction);
        c.positive("model.outline_tolerance", m.outline_tolerance);
        c.positive("model.line_max_width", m.line_max_width);
        c.non_negative("model.join_gap", m.join_gap);
        c.at_least("model.builtin_height", m.builtin_height as usize, 16);
    }
}

impl CenterParams {
    /// Sect. 4, the center points: each key's range.
    fn check(&self, c: &mut Checker) {
        let ce = self;
        c.positive("centers.epsilon", ce.epsilon);
        c.non_negative("centers.t_e", ce.t_e);
        c.non_negative("centers.epsilon_rel", ce.epsilon_rel);
        c.within("centers.max_wedge_deg", ce.max_wedge_deg, 0.0, 180.0);
        c.share("centers.parallel_sin", ce.parallel_sin);
        c.non_negative("centers.min_radius", ce.min_radius);
        c.positive("centers.index_cell", ce.index_cell);
    }
}

impl SmoothnessParams {
    /// Sect. 5, the smoothness, eq. (13): each key's range.
    fn check(&self, c: &mut Checker) {
        let sm = self;
        c.positive("smoothness.sigma1", sm.sigma1);
        c.positive("smoothness.sigma2", sm.sigma2);
        c.share("smoothness.eta", sm.eta);
    }
}

impl FilterParams {
    /// Sects. 3, 6, the particle filter: each key's range.
    fn check(&self, c: &mut Checker) {
        let f = self;
        c.at_least("filter.particles", f.particles, 1);
        c.at_least("filter.k", f.k, 1);
        c.share("filter.alpha", f.alpha);
        c.share("filter.resample_threshold", f.resample_threshold);
        c.positive("filter.motion_sigma_xy", f.motion_sigma_xy);
        c.positive("filter.motion_sigma_r", f.motion_sigma_r);
        c.positive("filter.sigma3", f.sigma3);
        c.share("filter.miss_likelihood", f.miss_likelihood);
        c.within("filter.max_rotation_deg", f.max_rotation_deg, 0.0, 180.0);
    }
}

impl DetectionParams {
    /// Detection: each key's range, by stage.
    fn check(&self, c: &mut Checker) {
        self.check_search(c);
        self.check_score(c);
        self.check_contour(c);
    }

    /// Starts, seeds, refinement, scale range and non-maximum suppression.
    fn check_search(&self, c: &mut Checker) {
        let d = self;
        c.positive("detection.scale_min", d.scale_min);
        c.positive("detection.scale_max", d.scale_max);
        c.holds(
            "detection.scale_max",
            d.scale_max >= d.scale_min,
            "must not be below detection.scale_min",
        );
        c.at_least("detection.max_detections", d.max_detections, 1);
        c.share("detection.nms_iou", d.nms_iou);
        c.share("detection.nms_containment", d.nms_containment);
        c.share("detection.box_vote_ratio", d.box_vote_ratio);
        c.share("detection.box_vote_iou", d.box_vote_iou);
        c.at_least("detection.starts", d.starts, 1);
        c.at_least("detection.walk_top", d.walk_top, 1);
        c.within("detection.refine_aspect", d.refine_aspect, 1.0, 2.0);
        c.within("detection.max_aspect", d.max_aspect, 1.0, 4.0);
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
        c.positive("detection.vote_cell", d.vote_cell);
        c.holds(
            "detection.vote_scale_step",
            d.vote_scale_step > 1.0,
            "must be above 1",
        );
    }

    /// Verification and the final score.
    fn check_score(&self, c: &mut Checker) {
        let d = self;
        c.at_least("detection.elastic_arcs", d.elastic_arcs, 1);
        c.non_negative("detection.elastic_reach", d.elastic_reach);
        c.non_negative("detection.rarity_power", d.rarity_power);
        c.at_least("detection.elastic_steps", d.elastic_steps, 1);
        c.positive("detection.verify_tolerance", d.verify_tolerance);
        c.within(
            "detection.orientation_tolerance_deg",
            d.orientation_tolerance_deg,
            0.0,
            90.0,
        );
        c.share("detection.verify_weight", d.verify_weight);
        c.at_least("detection.outline_points", d.outline_points, 8);
        c.at_least("detection.parts", d.parts, 1);
        c.share("detection.symmetry_weight", d.symmetry_weight);
        c.share("detection.overshoot_weight", d.overshoot_weight);
        c.within("detection.region_power", d.region_power, 0.0, 4.0);
        c.positive("detection.region_ring", d.region_ring);
        c.non_negative("detection.clutter_power", d.clutter_power);
        c.within("detection.strength_gamma", d.strength_gamma, 0.0, 4.0);
        c.share("detection.strength_reference", d.strength_reference);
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
    }

    /// The grouped contour and its tracing.
    fn check_contour(&self, c: &mut Checker) {
        let d = self;
        c.non_negative("detection.open_end_reach", d.open_end_reach);
        c.holds(
            "detection.contour_along",
            d.contour_along > 0.0 && d.contour_along <= 1.0,
            "must lie in (0, 1]: a share of the segment's length",
        );
        c.positive("detection.contour_walk_tolerance", d.contour_walk_tolerance);
        c.positive("detection.contour_tolerance", d.contour_tolerance);
        c.share("detection.contour_exclusive", d.contour_exclusive);
        c.share("detection.contour_colour_drop", d.contour_colour_drop);
        c.share("detection.contour_colour_join", d.contour_colour_join);
        c.positive(
            "detection.contour_colour_tolerance",
            d.contour_colour_tolerance,
        );
        c.non_negative("detection.trace_reach", d.trace_reach);
        c.positive("detection.trace_step", d.trace_step);
        c.positive("detection.trace_support", d.trace_support);
        c.non_negative("detection.trace_prior", d.trace_prior);
        c.share("detection.trace_colour", d.trace_colour);
        c.positive("detection.trace_colour_ratio", d.trace_colour_ratio);
        c.positive("detection.trace_colour_offset", d.trace_colour_offset);
    }
}
