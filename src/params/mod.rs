//! `Params`: every tunable of the method in one serde tree, loaded from `config/*.yaml`.
//!
//! Each section belongs to one stage of the pipeline and is passed down to it; no stage keeps
//! magic numbers of its own. Defaults are the values documented in `config/default.yaml`.
//! Unknown keys and out-of-range values are errors that name the key (`filter.particles`).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

mod checks;
mod detection;

pub use detection::{BoxFrom, DetectionParams};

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
    /// Canny on a colour frame's channels ([`crate::edges::from_colour_image`]): each
    /// pixel's gradient that of its channel of largest magnitude, so that a boundary between
    /// two colours of one brightness is an edge. Gray frames, and given edge maps, are as
    /// before. It costs the filters three times over (off by default; on in
    /// `config/photos.yaml`).
    pub colour: bool,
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
            colour: false,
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
        let text = include_str!("../../config/default.yaml");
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
        let fast = Params::from_yaml(include_str!("../../config/fast.yaml")).unwrap();
        let mut expected = Params::default();
        expected.filter.particles = 50;
        expected.detection.vote_seeds = 0;
        assert_eq!(fast, expected);
    }

    #[test]
    fn shipped_photos_preset_changes_only_the_filtering_before_canny() {
        let photos = Params::from_yaml(include_str!("../../config/photos.yaml")).unwrap();
        let mut expected = Params::default();
        expected.edges.colour = true;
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
