//! `sensor_msgs/Image` and `sensor_msgs/CompressedImage` to the gray image the pipeline takes
//! (with the colour image too when the message has colour, for the region contrast of
//! [`crate::grouping::region`]), and back (mono8) for the debug image. Every way a message can
//! be unusable is an error that says which field is wrong.

use image::{GrayImage, ImageFormat, ImageReader, RgbImage};

use super::msg::{CompressedImage, Header, Image};
use crate::error::{Error, Result};

/// Bounds on an incoming image (a guard against absurd sizes before allocating).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImageLimits {
    /// Largest accepted `width * height`.
    pub max_pixels: u64,
}

/// Bytes per pixel and the gray conversion of each supported raw encoding.
#[derive(Debug, Clone, Copy)]
enum Encoding {
    Mono8,
    Mono16,
    /// Three or four channels; `r`, `g`, `b` are the byte offsets of the colours.
    Color {
        bpp: usize,
        r: usize,
        g: usize,
        b: usize,
    },
}

impl Encoding {
    fn parse(name: &str) -> Option<Self> {
        Some(match name {
            "mono8" | "8UC1" => Encoding::Mono8,
            "mono16" | "16UC1" => Encoding::Mono16,
            "rgb8" => Encoding::Color {
                bpp: 3,
                r: 0,
                g: 1,
                b: 2,
            },
            "bgr8" | "8UC3" => Encoding::Color {
                bpp: 3,
                r: 2,
                g: 1,
                b: 0,
            },
            "rgba8" => Encoding::Color {
                bpp: 4,
                r: 0,
                g: 1,
                b: 2,
            },
            "bgra8" | "8UC4" => Encoding::Color {
                bpp: 4,
                r: 2,
                g: 1,
                b: 0,
            },
            _ => return None,
        })
    }

    fn bytes_per_pixel(self) -> usize {
        match self {
            Encoding::Mono8 => 1,
            Encoding::Mono16 => 2,
            Encoding::Color { bpp, .. } => bpp,
        }
    }
}

/// Rec. 709 luma in integer arithmetic, the weights `image`'s own `to_luma8` uses.
fn luma(r: u8, g: u8, b: u8) -> u8 {
    ((2126 * u32::from(r) + 7152 * u32::from(g) + 722 * u32::from(b) + 5000) / 10000) as u8
}

fn check_size(what: &str, width: u32, height: u32, limits: ImageLimits) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::image(
            what,
            format!("has zero size {width}x{height}"),
        ));
    }
    let pixels = u64::from(width) * u64::from(height);
    if pixels > limits.max_pixels {
        return Err(Error::image(
            what,
            format!(
                "size {width}x{height} exceeds the limit of {} pixels",
                limits.max_pixels
            ),
        ));
    }
    Ok(())
}

/// A decoded image message: the gray image the pipeline runs on and, when the message has
/// colour, the colour image ([`crate::grouping::Pipeline::run_coloured`] scores each detection
/// by its region's colour contrast with it).
#[derive(Debug, Clone, PartialEq)]
pub struct DecodedImage {
    /// 8-bit gray: colour as Rec. 709 luma, mono16 by its high byte.
    pub gray: GrayImage,
    /// `Some` for rgb8, bgr8, rgba8, bgra8 and for colour PNG or JPEG data (alpha dropped);
    /// `None` for mono8, mono16 and gray PNG or JPEG.
    pub colour: Option<RgbImage>,
}

impl DecodedImage {
    /// The pipeline's input and colour image for this frame ([`crate::grouping::Pipeline::
    /// run_coloured`]): an edge-strength map (`edge_map`) is thresholded rather than cannied,
    /// and carries no colours to compare across a contour.
    pub fn input(&self, edge_map: bool) -> (crate::grouping::FrameInput<'_>, Option<&RgbImage>) {
        let colour = if edge_map { None } else { self.colour.as_ref() };
        (
            crate::grouping::FrameInput::gray(&self.gray, edge_map),
            colour,
        )
    }
}

/// A raw `sensor_msgs/Image` (mono8, mono16, rgb8, bgr8, rgba8, bgra8) as 8-bit gray, and as
/// RGB when it has colour.
///
/// Colour becomes Rec. 709 luma; mono16 keeps its high byte (`is_bigendian` honoured).
/// `step` may exceed `width * bytes_per_pixel` (row padding) but `step * height` must equal
/// `data.len()`.
pub fn decode_image(msg: &Image, limits: ImageLimits) -> Result<DecodedImage> {
    let what = "sensor_msgs/Image";
    let enc = Encoding::parse(&msg.encoding).ok_or_else(|| {
        Error::image(
            what,
            format!(
                "unsupported encoding `{}` (supported: mono8, mono16, rgb8, bgr8, rgba8, bgra8)",
                msg.encoding
            ),
        )
    })?;
    check_size(what, msg.width, msg.height, limits)?;
    let (w, h, step) = (msg.width as usize, msg.height as usize, msg.step as usize);
    let row = w * enc.bytes_per_pixel();
    if step < row {
        return Err(Error::image(
            what,
            format!(
                "step {step} is less than width {w} * {} bytes per pixel of {}",
                enc.bytes_per_pixel(),
                msg.encoding
            ),
        ));
    }
    if step * h != msg.data.len() {
        return Err(Error::image(
            what,
            format!(
                "step {step} * height {h} = {} but data has {} bytes",
                step * h,
                msg.data.len()
            ),
        ));
    }
    let mut gray = Vec::with_capacity(w * h);
    let mut rgb = match enc {
        Encoding::Color { .. } => Vec::with_capacity(3 * w * h),
        _ => Vec::new(),
    };
    for line in msg.data.chunks_exact(step) {
        let px = &line[..row];
        match enc {
            Encoding::Mono8 => gray.extend_from_slice(px),
            Encoding::Mono16 => gray.extend(
                px.chunks_exact(2)
                    .map(|p| if msg.is_bigendian != 0 { p[0] } else { p[1] }),
            ),
            Encoding::Color { bpp, r, g, b } => {
                for p in px.chunks_exact(bpp) {
                    gray.push(luma(p[r], p[g], p[b]));
                    rgb.extend_from_slice(&[p[r], p[g], p[b]]);
                }
            }
        }
    }
    let mismatch = || Error::image(what, "internal size mismatch");
    let colour = match enc {
        Encoding::Color { .. } => {
            Some(RgbImage::from_raw(msg.width, msg.height, rgb).ok_or_else(mismatch)?)
        }
        _ => None,
    };
    Ok(DecodedImage {
        gray: GrayImage::from_raw(msg.width, msg.height, gray).ok_or_else(mismatch)?,
        colour,
    })
}

/// A `sensor_msgs/CompressedImage` (png or jpeg, as `format` says) as 8-bit gray, and as RGB
/// when the data has colour.
///
/// The size is checked against `limits` from the file header before the pixels are decoded.
pub fn decode_compressed(msg: &CompressedImage, limits: ImageLimits) -> Result<DecodedImage> {
    let what = "sensor_msgs/CompressedImage";
    let f = msg.format.to_ascii_lowercase();
    let format = if f.contains("png") {
        ImageFormat::Png
    } else if f.contains("jpeg") || f.contains("jpg") {
        ImageFormat::Jpeg
    } else {
        return Err(Error::image(
            what,
            format!("unsupported format `{}` (supported: png, jpeg)", msg.format),
        ));
    };
    if msg.data.is_empty() {
        return Err(Error::image(what, "has no data"));
    }
    let reader = ImageReader::with_format(std::io::Cursor::new(&msg.data), format);
    let (w, h) = reader
        .into_dimensions()
        .map_err(|e| Error::image(what, format!("corrupt {format:?} data: {e}")))?;
    check_size(what, w, h, limits)?;
    let img = image::load_from_memory_with_format(&msg.data, format)
        .map_err(|e| Error::image(what, format!("corrupt {format:?} data: {e}")))?;
    Ok(DecodedImage {
        gray: img.to_luma8(),
        colour: crate::grouping::region::colour_of(&img),
    })
}

/// A gray image as a mono8 `sensor_msgs/Image` with `header`.
pub fn gray_to_image(header: &Header, gray: &GrayImage) -> Image {
    Image {
        header: header.clone(),
        height: gray.height(),
        width: gray.width(),
        encoding: "mono8".into(),
        is_bigendian: 0,
        step: gray.width(),
        data: gray.as_raw().clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LIMITS: ImageLimits = ImageLimits {
        max_pixels: 1 << 20,
    };

    fn raw(encoding: &str, w: u32, h: u32, step: u32, data: Vec<u8>) -> Image {
        Image {
            encoding: encoding.into(),
            width: w,
            height: h,
            step,
            data,
            ..Image::default()
        }
    }

    #[test]
    fn every_encoding_gives_the_same_gray() {
        // 2x1: pure red, pure white; with one byte of row padding.
        let want = [luma(255, 0, 0), 255];
        let cases = [
            raw("rgb8", 2, 1, 7, vec![255, 0, 0, 255, 255, 255, 9]),
            raw("bgr8", 2, 1, 6, vec![0, 0, 255, 255, 255, 255]),
            raw("rgba8", 2, 1, 8, vec![255, 0, 0, 7, 255, 255, 255, 7]),
            raw("bgra8", 2, 1, 8, vec![0, 0, 255, 7, 255, 255, 255, 7]),
        ];
        for c in cases {
            let d = decode_image(&c, LIMITS).unwrap();
            assert_eq!(d.gray.as_raw().as_slice(), want, "{}", c.encoding);
            // The colour keeps its channels in RGB order whatever the encoding's order.
            let colour = d.colour.expect("a colour encoding gives the colour image");
            assert_eq!(
                colour.as_raw().as_slice(),
                [255, 0, 0, 255, 255, 255],
                "{}",
                c.encoding
            );
        }
        let m = decode_image(&raw("mono8", 2, 1, 3, vec![54, 255, 0]), LIMITS).unwrap();
        assert_eq!(m.gray.as_raw().as_slice(), [54, 255]);
        assert_eq!(m.colour, None);
        let mut le = raw("mono16", 1, 1, 2, vec![0x34, 0x12]);
        assert_eq!(decode_image(&le, LIMITS).unwrap().gray.as_raw()[0], 0x12);
        le.is_bigendian = 1;
        let be = decode_image(&le, LIMITS).unwrap();
        assert_eq!((be.gray.as_raw()[0], be.colour), (0x34, None));
    }

    #[test]
    fn bad_images_name_the_problem() {
        let e = |m: Image| decode_image(&m, LIMITS).unwrap_err().to_string();
        assert!(e(raw("yuv422", 2, 2, 4, vec![0; 8])).contains("unsupported encoding `yuv422`"));
        assert!(e(raw("mono8", 2, 2, 2, vec![0; 5])).contains("step 2 * height 2 = 4"));
        assert!(e(raw("rgb8", 2, 2, 4, vec![0; 8])).contains("step 4 is less than"));
        assert!(e(raw("mono8", 0, 2, 0, vec![])).contains("zero size"));
        assert!(e(raw("mono8", 2048, 2048, 2048, vec![])).contains("exceeds the limit"));
    }

    #[test]
    fn png_and_jpeg_decode_and_corrupt_data_is_refused() {
        let gray = GrayImage::from_fn(8, 6, |x, y| image::Luma([(x * 30 + y) as u8]));
        let mut png = Vec::new();
        gray.write_to(&mut std::io::Cursor::new(&mut png), ImageFormat::Png)
            .unwrap();
        let msg = CompressedImage {
            format: "mono8; png compressed".into(),
            data: png.clone(),
            ..CompressedImage::default()
        };
        let d = decode_compressed(&msg, LIMITS).unwrap();
        assert_eq!((&d.gray, &d.colour), (&gray, &None));
        let mut jpg = Vec::new();
        gray.write_to(&mut std::io::Cursor::new(&mut jpg), ImageFormat::Jpeg)
            .unwrap();
        let j = CompressedImage {
            format: "jpeg".into(),
            data: jpg,
            ..CompressedImage::default()
        };
        assert_eq!(
            decode_compressed(&j, LIMITS).unwrap().gray.dimensions(),
            (8, 6)
        );
        let mut bad = msg.clone();
        bad.data.truncate(png.len() / 2);
        let err = decode_compressed(&bad, LIMITS).unwrap_err().to_string();
        assert!(err.contains("corrupt Png"), "{err}");
        bad.data = vec![1, 2, 3, 4];
        assert!(decode_compressed(&bad, LIMITS).is_err());
        let tiny = ImageLimits { max_pixels: 10 };
        let err = decode_compressed(&msg, tiny).unwrap_err().to_string();
        assert!(err.contains("exceeds the limit"), "{err}");
        let t = CompressedImage {
            format: "tiff".into(),
            ..msg
        };
        assert!(
            decode_compressed(&t, LIMITS)
                .unwrap_err()
                .to_string()
                .contains("unsupported format")
        );
    }

    #[test]
    fn gray_round_trips_through_mono8() {
        let gray = GrayImage::from_fn(5, 3, |x, y| image::Luma([(x + 10 * y) as u8]));
        let msg = gray_to_image(&Header::default(), &gray);
        assert_eq!(decode_image(&msg, LIMITS).unwrap().gray, gray);
    }

    #[test]
    fn an_edge_map_frame_is_thresholded_and_leaves_its_colour_out() {
        let d = decode_image(&raw("rgb8", 1, 1, 3, vec![200, 10, 10]), LIMITS).unwrap();
        let (input, colour) = d.input(false);
        assert!(matches!(input, crate::grouping::FrameInput::Image(_)));
        assert_eq!(colour, d.colour.as_ref());
        let (input, colour) = d.input(true);
        assert!(matches!(input, crate::grouping::FrameInput::EdgeMap(_)));
        assert_eq!(colour, None);
    }

    #[test]
    fn colour_png_and_jpeg_keep_their_colour() {
        let rgb = RgbImage::from_fn(8, 6, |x, y| {
            image::Rgb([(x * 30) as u8, 200, (y * 40) as u8])
        });
        for (f, name) in [
            (ImageFormat::Png, "rgb8; png compressed"),
            (ImageFormat::Jpeg, "jpeg"),
        ] {
            let mut data = Vec::new();
            rgb.write_to(&mut std::io::Cursor::new(&mut data), f)
                .unwrap();
            let msg = CompressedImage {
                format: name.into(),
                data,
                ..CompressedImage::default()
            };
            let d = decode_compressed(&msg, LIMITS).unwrap();
            let colour = d.colour.expect(name);
            assert_eq!(colour.dimensions(), (8, 6));
            if f == ImageFormat::Png {
                assert_eq!(colour, rgb);
                assert_eq!(
                    d.gray,
                    image::DynamicImage::ImageRgb8(rgb.clone()).to_luma8()
                );
            } else {
                // Lossy, but the green channel stays far above the others' mean.
                assert!(colour.get_pixel(4, 3)[1] > 150, "{name}");
            }
        }
    }
}
