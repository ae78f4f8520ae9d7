//! The processing resolution (beyond the paper): a frame whose longer side exceeds
//! `edges.max_side` is shrunk before the front end, and its detections are mapped back to the
//! frame's own pixels. A camera's 1920x1080 frames then cost about what 640x360 ones do.
//!
//! A photograph is shrunk by averaging the pixels each smaller pixel covers (a box filter:
//! no aliasing, and quicker than a triangle filter). A given edge-strength map takes the
//! maximum of those pixels instead, since averaging would fade its one-pixel edges below
//! `edges.edge_map_threshold`.

use image::GrayImage;

use super::{Detection, FrameInput};

/// The size a `width` x `height` frame is processed at, or `None` when it is processed at its
/// own size (`max_side` 0, or its longer side within `max_side`).
pub fn processing_size(width: u32, height: u32, max_side: u32) -> Option<(u32, u32)> {
    let longer = width.max(height);
    if max_side == 0 || longer <= max_side {
        return None;
    }
    let s = max_side as f64 / longer as f64;
    let side = |v: u32| ((v as f64 * s).round() as u32).clamp(1, max_side);
    Some((side(width), side(height)))
}

/// A frame's input shrunk to the size it is processed at.
#[derive(Debug, Clone)]
pub enum Shrunk {
    Image(GrayImage),
    EdgeMap(GrayImage),
    ImageAndEdges { image: GrayImage, edges: GrayImage },
}

impl Shrunk {
    /// `input` at `size`: its photograph by [`photograph`], its edge map by [`edge_map`].
    pub fn of(input: FrameInput<'_>, size: (u32, u32)) -> Self {
        match input {
            FrameInput::Image(i) => Shrunk::Image(photograph(i, size)),
            FrameInput::EdgeMap(e) => Shrunk::EdgeMap(edge_map(e, size)),
            FrameInput::ImageAndEdges { image, edges } => Shrunk::ImageAndEdges {
                image: photograph(image, size),
                edges: edge_map(edges, size),
            },
        }
    }

    /// The pipeline's input.
    pub fn input(&self) -> FrameInput<'_> {
        match self {
            Shrunk::Image(i) => FrameInput::Image(i),
            Shrunk::EdgeMap(e) => FrameInput::EdgeMap(e),
            Shrunk::ImageAndEdges { image, edges } => FrameInput::ImageAndEdges { image, edges },
        }
    }
}

/// A photograph, gray or colour, at `size`: each pixel the mean of those it covers
/// (fast_image_resize's box convolution).
pub fn photograph<P>(
    image: &image::ImageBuffer<P, Vec<u8>>,
    size: (u32, u32),
) -> image::ImageBuffer<P, Vec<u8>>
where
    P: image::Pixel<Subpixel = u8>,
    image::ImageBuffer<P, Vec<u8>>:
        fast_image_resize::IntoImageView + fast_image_resize::IntoImageViewMut,
{
    use fast_image_resize::{FilterType, ResizeAlg, ResizeOptions, Resizer};
    let mut out = image::ImageBuffer::new(size.0, size.1);
    let options = ResizeOptions::new().resize_alg(ResizeAlg::Convolution(FilterType::Box));
    Resizer::new()
        .resize(image, &mut out, &options)
        .expect("a gray or RGB image shrinks into another of its pixel type");
    out
}

/// An edge-strength map at `size`: each pixel the strongest of the pixels whose centres fall
/// within it, so that thin edges keep their strength.
pub fn edge_map(edges: &GrayImage, size: (u32, u32)) -> GrayImage {
    let (w, h) = edges.dimensions();
    // The source pixels whose centres lie in `[i, i + 1)` of the smaller grid: those with
    // `(x + 0.5) / k` in that interval, `k` the shrink factor along the axis.
    let spans = |from: u32, to: u32| -> Vec<(u32, u32)> {
        let k = from as f64 / to as f64;
        (0..to)
            .map(|i| {
                let lo = ((i as f64 * k - 0.5).ceil().max(0.0)) as u32;
                let hi = ((((i + 1) as f64) * k - 0.5).ceil() as u32).clamp(lo + 1, from);
                (lo.min(from - 1), hi)
            })
            .collect()
    };
    let (xs, ys) = (spans(w, size.0), spans(h, size.1));
    // Row by row: the columns' maxima over the row's span, then over each column span.
    let (raw, w) = (edges.as_raw(), w as usize);
    let mut out = GrayImage::new(size.0, size.1);
    let mut columns = vec![0u8; w];
    for (row, &(y0, y1)) in out.chunks_exact_mut(size.0 as usize).zip(&ys) {
        columns.fill(0);
        for y in y0 as usize..y1 as usize {
            for (m, &v) in columns.iter_mut().zip(&raw[y * w..(y + 1) * w]) {
                *m = (*m).max(v);
            }
        }
        for (o, &(x0, x1)) in row.iter_mut().zip(&xs) {
            *o = columns[x0 as usize..x1 as usize]
                .iter()
                .copied()
                .max()
                .unwrap_or(0);
        }
    }
    out
}

/// Maps points of the processed frame back to the frame's own pixels (pixel centres onto
/// pixel centres, each axis by its own factor; radii by their mean).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Back {
    kx: f64,
    ky: f64,
}

impl Back {
    /// From the processed size to the frame's own.
    pub fn new(processed: (u32, u32), own: (u32, u32)) -> Self {
        Back {
            kx: own.0 as f64 / processed.0 as f64,
            ky: own.1 as f64 / processed.1 as f64,
        }
    }

    /// A point.
    pub fn point(&self, p: [f64; 2]) -> [f64; 2] {
        [(p[0] + 0.5) * self.kx - 0.5, (p[1] + 0.5) * self.ky - 0.5]
    }

    /// A length (a radius).
    pub fn length(&self, r: f64) -> f64 {
        r * 0.5 * (self.kx + self.ky)
    }

    /// A detection: its box, segments, skeleton and placement scale; the rest is unitless.
    pub fn detection(&self, d: &mut Detection) {
        let [x0, y0, x1, y1] = d.bbox;
        let (a, b) = (self.point([x0, y0]), self.point([x1, y1]));
        d.bbox = [a[0], a[1], b[0], b[1]];
        for s in &mut d.segments {
            s.a = self.point(s.a);
            s.b = self.point(s.b);
        }
        for q in &mut d.skeleton {
            let [x, y] = self.point([q[0], q[1]]);
            *q = [x, y, self.length(q[2])];
        }
        d.evidence.scale = self.length(d.evidence.scale);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_frames_longer_than_max_side_are_shrunk_keeping_their_aspect() {
        assert_eq!(processing_size(1920, 1080, 0), None);
        assert_eq!(processing_size(640, 480, 640), None);
        assert_eq!(processing_size(1920, 1080, 640), Some((640, 360)));
        assert_eq!(processing_size(1080, 1920, 640), Some((360, 640)));
        assert_eq!(processing_size(1281, 961, 640), Some((640, 480)));
        assert_eq!(processing_size(5000, 3, 640), Some((640, 1)));
    }

    #[test]
    fn a_thin_edge_keeps_its_strength_where_a_filter_would_fade_it() {
        // A one-pixel vertical edge at x = 5 of strength 200 and a fainter dot, 12x8 to 4x4.
        let mut e = GrayImage::new(12, 8);
        for y in 0..8 {
            e.put_pixel(5, y, image::Luma([200]));
        }
        e.put_pixel(11, 7, image::Luma([90]));
        let small = edge_map(&e, (4, 4));
        // Source columns 3..6 fall in the second output column (centres 3.5..5.5 / 3).
        for j in 0..4 {
            assert_eq!(small.get_pixel(1, j)[0], 200, "row {j}");
            assert_eq!(small.get_pixel(0, j)[0], 0);
            assert_eq!(small.get_pixel(2, j)[0], 0);
        }
        assert_eq!(small.get_pixel(3, 3)[0], 90);
        // Every source pixel lands in exactly one output pixel.
        let mut seen = vec![0u32; 12 * 8];
        let mut one = GrayImage::new(12, 8);
        for (x, y, p) in one.enumerate_pixels_mut() {
            p[0] = (((x * 7 + y * 3) % 250) + 1) as u8;
        }
        let small = edge_map(&one, (4, 4));
        for (i, j) in (0..4).flat_map(|i| (0..4).map(move |j| (i, j))) {
            let v = small.get_pixel(i, j)[0];
            // The maximum over exactly the 3x2 block of pixel (i, j).
            let block = (3 * i..3 * i + 3).flat_map(|x| (2 * j..2 * j + 2).map(move |y| (x, y)));
            let want = block
                .inspect(|&(x, y)| seen[(y * 12 + x) as usize] += 1)
                .map(|(x, y)| one.get_pixel(x, y)[0])
                .max();
            assert_eq!(Some(v), want, "({i}, {j})");
        }
        assert!(seen.iter().all(|&n| n == 1));
        // An averaged photograph fades the same edge: why edge maps are not averaged.
        assert!(photograph(&e, (4, 4)).get_pixel(1, 1)[0] < 120);
    }

    #[test]
    fn points_map_pixel_centres_onto_pixel_centres() {
        let back = Back::new((640, 360), (1920, 1080));
        // The processed pixel 0 covers source pixels 0..3, centred on 1.
        assert_eq!(back.point([0.0, 0.0]), [1.0, 1.0]);
        assert_eq!(back.point([639.0, 359.0]), [1918.0, 1078.0]);
        assert_eq!(back.length(2.0), 6.0);
        let mut d = Detection {
            model: "m".into(),
            score: 0.5,
            bbox: [10.0, 20.0, 30.0, 40.0],
            segments: vec![crate::segments::Segment::new([10.0, 20.0], [30.0, 20.0])],
            skeleton: vec![[20.0, 30.0, 5.0]],
            evidence: Default::default(),
        };
        d.evidence.scale = 0.5;
        back.detection(&mut d);
        assert_eq!(d.bbox, [31.0, 61.0, 91.0, 121.0]);
        assert_eq!(
            (d.segments[0].a, d.segments[0].b),
            ([31.0, 61.0], [91.0, 61.0])
        );
        assert_eq!(d.skeleton, vec![[61.0, 91.0, 15.0]]);
        assert_eq!((d.score, d.evidence.scale), (0.5, 1.5));
    }
}
