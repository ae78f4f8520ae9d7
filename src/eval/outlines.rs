//! The ground-truth outlines of an ETHZ image: one mask per instance or one gray level per
//! instance in a shared file, a few pixels thick, thinned to one pixel ([`thin::pixels`]) and
//! matched to the image's boxes by overlap (their order is not the boxes').

use image::GrayImage;

use super::dataset::{ImageEntry, load_gray_sized};
use crate::edges::thin;
use crate::eval::metrics::{Box4, iou};

/// An outline instance is matched to a ground-truth box when the IoU of the outline's pixel
/// bounding box with that box is at least this (boxes and outlines were drawn separately, so
/// they do not coincide exactly).
pub const OUTLINE_MATCH_MIN_IOU: f64 = 0.3;

/// Gray levels of a `*_outlines.pgm` covering fewer pixels than this are stray marks, not an
/// instance.
pub const OUTLINE_MIN_PIXELS: usize = 20;

/// How a class stores its ground-truth outlines.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum OutlineKind {
    /// One `<image>.mask.<i>.png` per instance.
    MaskPerInstance,
    /// All instances in `<image>_<class>_outlines.pgm`, one gray level each.
    GrayLevels,
}

/// A ground-truth outline instance, thinned to one pixel.
#[derive(Debug, Clone, PartialEq)]
pub struct Outline {
    /// The file it came from, and the gray level for `*_outlines.pgm`.
    pub source: String,
    /// Bounding box of the (unthinned) outline pixels, `[x0, y0, x1, y1]` inclusive.
    pub bbox: Box4,
    /// The thinned outline pixels.
    pub pixels: Vec<[u32; 2]>,
}

/// An image's outlines matched to its ground-truth boxes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MatchedOutlines {
    /// `per_box[i]` is the outline of `boxes[i]`, if one overlaps it.
    pub per_box: Vec<Option<Outline>>,
    /// Outlines overlapping no box (e.g. `Giraffes/tisa`'s unboxed giraffe).
    pub unmatched: Vec<Outline>,
    /// Outline files that could not be read or are not at the image's size, with the
    /// reason: their boxes get no boundary measure, and the detection rates are unaffected.
    pub unreadable: Vec<String>,
}

impl ImageEntry {
    /// Loads, thins and matches the outlines to the boxes; a file that cannot be used is
    /// set aside in [`MatchedOutlines::unreadable`].
    pub fn load_outlines(&self) -> MatchedOutlines {
        let (mut instances, mut unreadable) = (Vec::new(), Vec::new());
        for path in &self.outline_files {
            let gray = match load_gray_sized(path, self.width, self.height) {
                Ok(gray) => gray,
                Err(e) => {
                    unreadable.push(e.to_string());
                    continue;
                }
            };
            let what = path.display().to_string();
            let counts = level_counts(&gray);
            let background = most_common_level(&counts);
            match self.class.outline_kind() {
                OutlineKind::MaskPerInstance => {
                    instances.extend(instance(&gray, |v| v != background, what));
                }
                OutlineKind::GrayLevels => {
                    for level in 0..=255u8 {
                        if level != background && counts[level as usize] >= OUTLINE_MIN_PIXELS {
                            let source = format!("{what} (gray {level})");
                            instances.extend(instance(&gray, |v| v == level, source));
                        }
                    }
                }
            }
        }
        let mut matched = match_outlines(&self.boxes, instances);
        matched.unreadable = unreadable;
        matched
    }
}

/// How many pixels of `gray` have each level.
fn level_counts(gray: &GrayImage) -> [usize; 256] {
    let mut counts = [0usize; 256];
    gray.pixels().for_each(|p| counts[p[0] as usize] += 1);
    counts
}

/// The gray level covering most pixels (the outline files' background is not always 0).
fn most_common_level(counts: &[usize; 256]) -> u8 {
    (0..=255u8).max_by_key(|&v| counts[v as usize]).unwrap_or(0)
}

/// The pixels of `gray` selected by `is_on`, thinned; `None` if there are none.
fn instance(gray: &GrayImage, is_on: impl Fn(u8) -> bool, source: String) -> Option<Outline> {
    let mask = GrayImage::from_fn(gray.width(), gray.height(), |x, y| {
        image::Luma([u8::from(is_on(gray.get_pixel(x, y)[0]))])
    });
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in mask.enumerate_pixels() {
        if p[0] != 0 {
            (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
        }
    }
    if x0 > x1 {
        return None;
    }
    let pixels = thin::pixels(&mask);
    Some(Outline {
        source,
        bbox: [x0 as f64, y0 as f64, x1 as f64, y1 as f64],
        pixels,
    })
}

/// Matches outline instances to boxes greedily by decreasing IoU of their bounding boxes.
fn match_outlines(boxes: &[Box4], outlines: Vec<Outline>) -> MatchedOutlines {
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (b, gt) in boxes.iter().enumerate() {
        for (o, outline) in outlines.iter().enumerate() {
            let overlap = iou(gt, &outline.bbox);
            if overlap >= OUTLINE_MATCH_MIN_IOU {
                pairs.push((overlap, b, o));
            }
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut box_of = vec![None; outlines.len()];
    let mut taken = vec![false; boxes.len()];
    for (_, b, o) in pairs {
        if !taken[b] && box_of[o].is_none() {
            taken[b] = true;
            box_of[o] = Some(b);
        }
    }
    let mut result = MatchedOutlines {
        per_box: vec![None; boxes.len()],
        unmatched: Vec::new(),
        unreadable: Vec::new(),
    };
    for (outline, b) in outlines.into_iter().zip(box_of) {
        match b {
            Some(b) => result.per_box[b] = Some(outline),
            None => result.unmatched.push(outline),
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outline_at(bbox: Box4) -> Outline {
        Outline {
            source: "t".into(),
            bbox,
            pixels: vec![],
        }
    }

    #[test]
    fn outlines_match_boxes_by_overlap_not_order() {
        let boxes = [[0.0, 0.0, 10.0, 10.0], [50.0, 50.0, 70.0, 80.0]];
        let outlines = vec![
            outline_at([51.0, 49.0, 69.0, 81.0]),
            outline_at([200.0, 200.0, 220.0, 220.0]),
            outline_at([1.0, 0.0, 10.0, 9.0]),
        ];
        let m = match_outlines(&boxes, outlines);
        assert_eq!(m.per_box[0].as_ref().unwrap().bbox[0], 1.0);
        assert_eq!(m.per_box[1].as_ref().unwrap().bbox[0], 51.0);
        assert_eq!(m.unmatched.len(), 1);
        assert_eq!(m.unmatched[0].bbox[0], 200.0);
    }
}
