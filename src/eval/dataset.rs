//! The ETHZ Shape Classes layout (Ferrari et al., ECCV 2006 / IJCV 2009): class folders of
//! images, their Berkeley edge maps, ground-truth boxes and ground-truth outlines.
//!
//! Per image `<name>.jpg` of a class folder: `<name>_edges.tif`, `<name>_<class>.groundtruth`
//! (one `x0 y0 x1 y1` box per line, possibly fractional) and outlines, either one
//! `<name>[_suffix].mask.<i>.png` per instance (applelogos, bottles, giraffes) or one
//! `<name>[_suffix]_<class>_outlines.pgm` with one gray level per instance (mugs, swans). The
//! outlines are a few pixels thick; [`ImageEntry::load_outlines`] thins them to one pixel and
//! matches them to the boxes by overlap, since their order is not the order of the boxes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use image::GrayImage;
use serde::{Deserialize, Serialize};

use super::outlines::OutlineKind;
pub use super::outlines::{MatchedOutlines, OUTLINE_MATCH_MIN_IOU, OUTLINE_MIN_PIXELS, Outline};
use crate::error::{Error, Result};
use crate::eval::metrics::Box4;

/// The five ETHZ shape classes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Class {
    Applelogos,
    Bottles,
    Giraffes,
    Mugs,
    Swans,
}

impl Class {
    /// All classes, in the dataset's order.
    pub const ALL: [Class; 5] = [
        Class::Applelogos,
        Class::Bottles,
        Class::Giraffes,
        Class::Mugs,
        Class::Swans,
    ];

    /// The class name used in file names (`applelogos`).
    pub fn name(self) -> &'static str {
        match self {
            Class::Applelogos => "applelogos",
            Class::Bottles => "bottles",
            Class::Giraffes => "giraffes",
            Class::Mugs => "mugs",
            Class::Swans => "swans",
        }
    }

    /// The class folder (`Applelogos`).
    pub fn dir(self) -> &'static str {
        match self {
            Class::Applelogos => "Applelogos",
            Class::Bottles => "Bottles",
            Class::Giraffes => "Giraffes",
            Class::Mugs => "Mugs",
            Class::Swans => "Swans",
        }
    }

    /// The file name of the class's hand drawing in the models folder (`applelogo.tif`).
    pub fn model_file(self) -> &'static str {
        match self {
            Class::Applelogos => "applelogo.tif",
            Class::Bottles => "bottle.tif",
            Class::Giraffes => "giraffe.tif",
            Class::Mugs => "mug.tif",
            Class::Swans => "swan.tif",
        }
    }

    /// Parses a class by name, folder or model name, any case (`mugs`, `Mugs`, `mug`).
    pub fn parse(text: &str) -> Result<Class> {
        let t = text.trim().to_ascii_lowercase();
        Class::ALL
            .into_iter()
            .find(|c| t == c.name() || t == c.name().trim_end_matches('s'))
            .ok_or_else(|| {
                Error::input(
                    format!("class `{text}`"),
                    "unknown (applelogos, bottles, giraffes, mugs, swans)",
                )
            })
    }

    pub(super) fn outline_kind(self) -> OutlineKind {
        match self {
            Class::Mugs | Class::Swans => OutlineKind::GrayLevels,
            _ => OutlineKind::MaskPerInstance,
        }
    }
}

/// Where the front end's edges come from on a dataset image (`eval --edges`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EdgeSource {
    /// The edge map the dataset ships (`*_edges.tif`, the Berkeley edges of ETHZ): the
    /// benchmark's protocol.
    #[default]
    Given,
    /// Canny on the photograph itself (`*.jpg`), as the live node runs on camera images.
    Canny,
}

/// One image of the dataset with its ground truth boxes and the files around it.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageEntry {
    pub class: Class,
    /// File stem (`bigwindow`); unique within its class, not across classes.
    pub name: String,
    pub image_path: PathBuf,
    pub edges_path: PathBuf,
    pub groundtruth_path: PathBuf,
    /// Size of the image (read from the JPEG header).
    pub width: u32,
    pub height: u32,
    /// Ground-truth boxes of its class, in file order.
    pub boxes: Vec<Box4>,
    /// Outline files, sorted by name (none for `Giraffes/white`).
    pub outline_files: Vec<PathBuf>,
}

/// An image set aside when the dataset is read: its ground truth or its header could not
/// be read, so it is not evaluated and its instances are not counted.
#[derive(Debug, Clone, PartialEq)]
pub struct SetAside {
    pub class: Class,
    /// `Class/name`.
    pub image: String,
    /// What is wrong, naming the file.
    pub error: String,
}

/// The dataset: every image of every class folder, sorted by class then name.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    pub root: PathBuf,
    /// Where the hand drawings are read: `root/models` unless the user gives another folder
    /// (`eval --models`) with the same file names.
    pub models_dir: PathBuf,
    pub images: Vec<ImageEntry>,
    /// Outline files whose name belongs to no image of their folder: left out of the
    /// boundary measure, not fatal (the detection rates do not need them; `eval` warns).
    pub stray_outlines: Vec<PathBuf>,
    /// Images whose ground truth or JPEG header could not be read: one bad file does not
    /// stop the evaluation of the rest (`eval` names them in its table and results).
    pub set_aside: Vec<SetAside>,
}

impl Dataset {
    /// Reads the layout under `root`: lists the class folders, parses every `.groundtruth`,
    /// reads each image's size, and assigns the outline files to their images. A class
    /// folder that cannot be listed or holds no image is an error; an image whose ground
    /// truth or header cannot be read is set aside ([`Dataset::set_aside`]). Errors name the
    /// file at fault. Edge maps are read (and found missing) only when an image is run.
    pub fn open(root: &Path) -> Result<Dataset> {
        let mut set = Dataset {
            root: root.to_path_buf(),
            models_dir: root.join("models"),
            images: Vec::new(),
            stray_outlines: Vec::new(),
            set_aside: Vec::new(),
        };
        for class in Class::ALL {
            read_class(root, class, &mut set)?;
        }
        Ok(set)
    }

    /// Path of the class's hand drawing.
    pub fn model_path(&self, class: Class) -> PathBuf {
        self.models_dir.join(class.model_file())
    }

    /// Number of ground-truth instances of `class` over the whole set.
    pub fn instances(&self, class: Class) -> usize {
        self.images
            .iter()
            .filter(|i| i.class == class)
            .map(|i| i.boxes.len())
            .sum()
    }

    /// Keeps only the first `n` images (by name) of each class, for quick tuning runs
    /// (set-aside images are among those counted: the same names as a clean copy keeps).
    pub fn truncate_per_class(&mut self, n: usize) {
        let mut ids: Vec<(Class, String)> = self
            .images
            .iter()
            .map(|i| (i.class, i.id()))
            .chain(self.set_aside.iter().map(|s| (s.class, s.image.clone())))
            .collect();
        ids.sort();
        let mut seen = BTreeMap::new();
        let kept: std::collections::BTreeSet<String> = ids
            .into_iter()
            .filter(|(class, _)| {
                let k = seen.entry(*class).or_insert(0usize);
                *k += 1;
                *k <= n
            })
            .map(|(_, id)| id)
            .collect();
        self.images.retain(|i| kept.contains(&i.id()));
        self.set_aside.retain(|s| kept.contains(&s.image));
    }
}

fn list_dir(dir: &Path) -> Result<Vec<String>> {
    let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
    let mut names = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        if let Some(name) = entry.file_name().to_str() {
            names.push(name.to_string());
        }
    }
    names.sort();
    Ok(names)
}

/// The stem of a photograph's file name: `.jpg` or `.jpeg`, in either case.
fn photo_stem(file: &str) -> Option<&str> {
    let (stem, ext) = file.rsplit_once('.')?;
    (ext.eq_ignore_ascii_case("jpg") || ext.eq_ignore_ascii_case("jpeg")).then_some(stem)
}

/// The class's folder under `root`: `Applelogos`, or a folder of that name in another case
/// (`applelogos`) when there is no exact match.
fn class_dir(root: &Path, class: Class) -> PathBuf {
    let exact = root.join(class.dir());
    if exact.is_dir() {
        return exact;
    }
    list_dir(root)
        .ok()
        .and_then(|names| {
            names
                .into_iter()
                .find(|n| n.eq_ignore_ascii_case(class.dir()) && root.join(n).is_dir())
        })
        .map_or(exact, |n| root.join(n))
}

/// The images of one class folder into `set`, with the outline files that belong to none of
/// them and the images that cannot be read.
fn read_class(root: &Path, class: Class, set: &mut Dataset) -> Result<()> {
    let dir = class_dir(root, class);
    let files = list_dir(&dir)?;
    let photos: Vec<(&str, &String)> = files
        .iter()
        .filter_map(|f| Some((photo_stem(f)?, f)))
        .collect();
    let stems: Vec<&str> = photos.iter().map(|(s, _)| *s).collect();
    if stems.is_empty() {
        return Err(Error::input(
            dir.display().to_string(),
            "holds no .jpg image",
        ));
    }
    let mut outlines: BTreeMap<&str, Vec<PathBuf>> = BTreeMap::new();
    let pgm_suffix = format!("_{}_outlines.pgm", class.name());
    for f in &files {
        let stem = match class.outline_kind() {
            OutlineKind::MaskPerInstance => f.split_once(".mask.").map(|(s, _)| s),
            OutlineKind::GrayLevels => f.strip_suffix(&pgm_suffix),
        };
        let Some(stem) = stem else { continue };
        match owner_of(stem, &stems) {
            Some(owner) => outlines.entry(owner).or_default().push(dir.join(f)),
            None => set.stray_outlines.push(dir.join(f)),
        }
    }
    for (stem, file) in photos {
        let image_path = dir.join(file);
        let edges_path = dir.join(format!("{stem}_edges.tif"));
        let groundtruth_path = dir.join(format!("{stem}_{}.groundtruth", class.name()));
        let header = image::image_dimensions(&image_path)
            .map_err(|e| Error::image(image_path.display().to_string(), e));
        let boxes = std::fs::read_to_string(&groundtruth_path)
            .map_err(|e| Error::io(&groundtruth_path, e))
            .and_then(|text| parse_groundtruth(&text, &groundtruth_path.display().to_string()));
        let ((width, height), boxes) = match header.and_then(|size| Ok((size, boxes?))) {
            Ok(read) => read,
            Err(e) => {
                set.set_aside.push(SetAside {
                    class,
                    image: format!("{}/{stem}", class.dir()),
                    error: e.to_string(),
                });
                continue;
            }
        };
        set.images.push(ImageEntry {
            class,
            name: stem.to_string(),
            image_path,
            edges_path,
            groundtruth_path,
            width,
            height,
            boxes,
            outline_files: outlines.remove(stem).unwrap_or_default(),
        });
    }
    Ok(())
}

/// The image an outline file stem belongs to: the stem itself, or the stem with trailing
/// `_suffix` parts removed (`double_big` -> `double`), longest image name first.
fn owner_of<'a>(stem: &str, images: &[&'a str]) -> Option<&'a str> {
    let mut candidate = stem;
    loop {
        if let Some(found) = images.iter().find(|i| **i == candidate) {
            return Some(found);
        }
        candidate = &candidate[..candidate.rfind('_')?];
    }
}

/// Parses a `.groundtruth` file: one `x0 y0 x1 y1` box per non-empty line.
pub fn parse_groundtruth(text: &str, what: &str) -> Result<Vec<Box4>> {
    let mut boxes = Vec::new();
    for (n, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let bad = |reason: String| Error::input(format!("{what} line {}", n + 1), reason);
        let values = line
            .split_whitespace()
            .map(|v| {
                v.parse::<f64>()
                    .map_err(|_| bad(format!("`{v}` is not a number")))
            })
            .collect::<Result<Vec<f64>>>()?;
        let [x0, y0, x1, y1] = values[..] else {
            return Err(bad(format!("has {} numbers, expected 4", values.len())));
        };
        if !(x1 > x0 && y1 > y0) || values.iter().any(|v| !v.is_finite()) {
            return Err(bad(format!(
                "box {x0} {y0} {x1} {y1} is empty or not finite"
            )));
        }
        boxes.push([x0, y0, x1, y1]);
    }
    Ok(boxes)
}

impl ImageEntry {
    /// `Class/name`, unique over the dataset.
    pub fn id(&self) -> String {
        format!("{}/{}", self.class.dir(), self.name)
    }

    /// Loads the photograph (`*.jpg`) in gray.
    pub fn load_gray(&self) -> Result<GrayImage> {
        load_gray_sized(&self.image_path, self.width, self.height)
    }

    /// Loads the photograph (`*.jpg`) in colour, for the region contrast of the detections
    /// ([`crate::grouping::region`]); `None` for a gray photograph, which the node and
    /// `replay` would get as mono8 and score without it.
    pub fn load_colour(&self) -> Result<Option<image::RgbImage>> {
        let img = open_sized(&self.image_path, self.width, self.height)?;
        Ok(crate::grouping::region::colour_of(&img))
    }

    /// [`ImageEntry::load_input`] and [`ImageEntry::load_colour`] together, the photograph
    /// decoded once when it is the input too (Canny). The colour has its own result: an
    /// edge map is still usable when the photograph beside it is not.
    pub fn load_frame(
        &self,
        source: EdgeSource,
    ) -> Result<(GrayImage, Result<Option<image::RgbImage>>)> {
        match source {
            EdgeSource::Given => Ok((self.load_edges()?, self.load_colour())),
            EdgeSource::Canny => {
                let photo = open_sized(&self.image_path, self.width, self.height)?;
                let colour = crate::grouping::region::colour_of(&photo);
                Ok((photo.into_luma8(), Ok(colour)))
            }
        }
    }

    /// The front end's input for this image: its edge map, or its photograph in gray for
    /// Canny.
    pub fn load_input(&self, source: EdgeSource) -> Result<GrayImage> {
        match source {
            EdgeSource::Given => self.load_edges(),
            EdgeSource::Canny => self.load_gray(),
        }
    }

    /// Loads the edge map (`*_edges.tif`, 8-bit gray, at the image's size).
    pub fn load_edges(&self) -> Result<GrayImage> {
        if !self.edges_path.is_file() {
            return Err(Error::input(
                self.edges_path.display().to_string(),
                "missing",
            ));
        }
        load_gray_sized(&self.edges_path, self.width, self.height)
    }
}

pub(super) fn load_gray_sized(path: &Path, width: u32, height: u32) -> Result<GrayImage> {
    Ok(open_sized(path, width, height)?.into_luma8())
}

/// Decodes `path`, which must be `width` x `height` (the size its image's header gave).
fn open_sized(path: &Path, width: u32, height: u32) -> Result<image::DynamicImage> {
    let img = image::open(path).map_err(|e| Error::image(path.display().to_string(), e))?;
    if img.width() != width || img.height() != height {
        return Err(Error::image(
            path.display().to_string(),
            format!(
                "is {}x{} but its image is {width}x{height}",
                img.width(),
                img.height()
            ),
        ));
    }
    Ok(img)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groundtruth_parses_fractional_and_rejects_bad_lines() {
        let boxes = parse_groundtruth("375.8 243.9 530.5 355.9 \n\n1 2 3 4\n", "t").unwrap();
        assert_eq!(
            boxes,
            vec![[375.8, 243.9, 530.5, 355.9], [1.0, 2.0, 3.0, 4.0]]
        );
        let err = parse_groundtruth("1 2 3\n", "f.groundtruth").unwrap_err();
        assert!(err.to_string().contains("f.groundtruth line 1"), "{err}");
        assert!(parse_groundtruth("1 2 x 4", "t").is_err());
        assert!(parse_groundtruth("5 5 1 1", "t").is_err());
    }

    #[test]
    fn outline_files_find_their_image_through_suffixes() {
        let images = ["double", "stripes_small", "a"];
        assert_eq!(owner_of("double_big", &images), Some("double"));
        assert_eq!(owner_of("stripes_small", &images), Some("stripes_small"));
        assert_eq!(
            owner_of("stripes_small_half", &images),
            Some("stripes_small")
        );
        assert_eq!(owner_of("other_half", &images), None);
    }

    #[test]
    fn stray_outlines_missing_edge_maps_and_bad_ground_truth_are_named_not_fatal() {
        let root = tempfile::tempdir().unwrap();
        let write_image = |class: Class, stem: &str| {
            let dir = root.path().join(class.dir());
            std::fs::create_dir_all(&dir).unwrap();
            let gray = image::GrayImage::new(40, 30);
            gray.save(dir.join(format!("{stem}.jpg"))).unwrap();
            gray.save(dir.join(format!("{stem}_edges.tif"))).unwrap();
            let gt = dir.join(format!("{stem}_{}.groundtruth", class.name()));
            std::fs::write(gt, "1 2 30 20\n").unwrap();
        };
        for class in Class::ALL {
            write_image(class, "one");
        }
        let mugs = root.path().join("Mugs");
        std::fs::write(mugs.join("one_mugs_outlines.pgm"), b"").unwrap();
        std::fs::write(mugs.join("nobody_mugs_outlines.pgm"), b"").unwrap();
        let set = Dataset::open(root.path()).unwrap();
        assert_eq!(set.images.len(), 5);
        assert_eq!(
            set.stray_outlines,
            vec![mugs.join("nobody_mugs_outlines.pgm")]
        );
        let mug = set.images.iter().find(|i| i.class == Class::Mugs).unwrap();
        assert_eq!(mug.outline_files, vec![mugs.join("one_mugs_outlines.pgm")]);
        // An outline file that is no image, or not at the image's size, is set aside with
        // its reason; the box just has no outline.
        let read = mug.load_outlines();
        assert_eq!(read.per_box, vec![None]);
        assert_eq!(read.unreadable.len(), 1, "{:?}", read.unreadable);
        image::GrayImage::new(20, 15)
            .save(mugs.join("one_mugs_outlines.pgm"))
            .unwrap();
        let read = mug.load_outlines();
        assert!(
            read.unreadable[0].contains("is 20x15 but its image is 40x30"),
            "{:?}",
            read.unreadable
        );
        // An image without its edge map is read; loading its edge map is an error that
        // names the file (`eval` skips that image, not the whole set).
        std::fs::remove_file(mugs.join("one_edges.tif")).unwrap();
        let set = Dataset::open(root.path()).unwrap();
        let mug = set.images.iter().find(|i| i.class == Class::Mugs).unwrap();
        let err = mug.load_edges().unwrap_err().to_string();
        assert!(
            err.contains("one_edges.tif") && err.contains("missing"),
            "{err}"
        );
        // Photographs named `.JPG` or `.jpeg` are images too; one whose ground truth does
        // not parse, or has none, is set aside with the file named, and the others stay.
        let swans = root.path().join("Swans");
        let gray = image::GrayImage::new(40, 30);
        gray.save_with_format(swans.join("upper.JPG"), image::ImageFormat::Jpeg)
            .unwrap();
        std::fs::write(swans.join("upper_swans.groundtruth"), "1 2 30 20\n").unwrap();
        gray.save_with_format(swans.join("bad.jpeg"), image::ImageFormat::Jpeg)
            .unwrap();
        std::fs::write(swans.join("bad_swans.groundtruth"), "1 2 30\n").unwrap();
        gray.save_with_format(swans.join("bare.jpg"), image::ImageFormat::Jpeg)
            .unwrap();
        let set = Dataset::open(root.path()).unwrap();
        let swan_ids: Vec<String> = set
            .images
            .iter()
            .filter(|i| i.class == Class::Swans)
            .map(|i| i.id())
            .collect();
        assert_eq!(swan_ids, ["Swans/one", "Swans/upper"]);
        assert_eq!(set.images.len(), 6);
        let aside: Vec<(&str, &str)> = set
            .set_aside
            .iter()
            .map(|s| (s.image.as_str(), s.error.as_str()))
            .collect();
        assert_eq!(aside.len(), 2, "{aside:?}");
        assert_eq!(aside[0].0, "Swans/bad");
        assert!(aside[0].1.contains("bad_swans.groundtruth"), "{aside:?}");
        assert!(aside[0].1.contains("expected 4"), "{aside:?}");
        assert_eq!(aside[1].0, "Swans/bare");
        assert!(aside[1].1.contains("bare_swans.groundtruth"), "{aside:?}");
        // Quick runs keep the first images by name, set-aside ones among them.
        let mut first = set.clone();
        first.truncate_per_class(1);
        assert_eq!(first.images.len(), 4);
        assert_eq!(first.set_aside.len(), 1);
        assert_eq!(first.set_aside[0].image, "Swans/bad");
    }

    #[test]
    fn class_folders_are_found_whatever_their_case() {
        let root = tempfile::tempdir().unwrap();
        for class in Class::ALL {
            let dir = root.path().join(class.dir().to_lowercase());
            std::fs::create_dir_all(&dir).unwrap();
            image::GrayImage::new(40, 30)
                .save(dir.join("one.jpg"))
                .unwrap();
            let gt = dir.join(format!("one_{}.groundtruth", class.name()));
            std::fs::write(gt, "1 2 30 20\n").unwrap();
        }
        let set = Dataset::open(root.path()).unwrap();
        let ids: Vec<String> = set.images.iter().map(ImageEntry::id).collect();
        assert_eq!(
            ids,
            [
                "Applelogos/one",
                "Bottles/one",
                "Giraffes/one",
                "Mugs/one",
                "Swans/one"
            ]
        );
        assert!(
            set.images[3]
                .image_path
                .starts_with(root.path().join("mugs"))
        );
        // A missing class folder is still an error that names it.
        std::fs::remove_dir_all(root.path().join("swans")).unwrap();
        let err = Dataset::open(root.path()).unwrap_err().to_string();
        assert!(err.contains("Swans"), "{err}");
    }

    #[test]
    fn class_names_parse() {
        assert_eq!(Class::parse("Mug").unwrap(), Class::Mugs);
        assert_eq!(Class::parse("applelogos").unwrap(), Class::Applelogos);
        assert!(Class::parse("cats").is_err());
    }
}
