//! Bad input to the engine gets a clear error naming the problem.

use contour_grouping::grouping::{FrameInput, NoObserver, Pipeline};
use contour_grouping::model;
use contour_grouping::params::Params;
use image::GrayImage;

fn bottle() -> contour_grouping::ShapeModel {
    model::build_builtin("bottle", &Params::default().model).expect("model")
}

#[test]
fn image_too_small_for_the_model() {
    let p = Pipeline::new(Params::default(), vec![bottle()]).unwrap();
    let tiny = GrayImage::new(12, 10);
    let err = p
        .run(FrameInput::Image(&tiny), &mut NoObserver)
        .unwrap_err()
        .to_string();
    assert!(err.contains("too small") && err.contains("bottle"), "{err}");
}

#[test]
fn edge_map_of_another_size() {
    let p = Pipeline::new(Params::default(), vec![bottle()]).unwrap();
    let (img, edges) = (GrayImage::new(200, 150), GrayImage::new(100, 150));
    let input = FrameInput::ImageAndEdges {
        image: &img,
        edges: &edges,
    };
    let err = p.run(input, &mut NoObserver).unwrap_err().to_string();
    assert!(err.contains("edge map") && err.contains("100x150"), "{err}");
}

#[test]
fn colour_image_of_another_size() {
    let p = Pipeline::new(Params::default(), vec![bottle()]).unwrap();
    let (img, colour) = (GrayImage::new(200, 150), image::RgbImage::new(200, 100));
    let err = p
        .run_coloured(FrameInput::Image(&img), Some(&colour), &mut NoObserver)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("colour image") && err.contains("200x100"),
        "{err}"
    );
}

#[test]
fn model_of_the_wrong_version() {
    let mut m = bottle();
    m.format_version = 99;
    let err = Pipeline::new(Params::default(), vec![m])
        .unwrap_err()
        .to_string();
    assert!(err.contains("format_version 99"), "{err}");
    let mut m = bottle();
    m.paths.clear();
    let err = Pipeline::new(Params::default(), vec![m])
        .unwrap_err()
        .to_string();
    assert!(err.contains("path"), "{err}");
}

#[test]
fn empty_frame_gives_no_detection_and_counts() {
    let p = Pipeline::new(Params::default(), vec![bottle()]).unwrap();
    let blank = GrayImage::from_pixel(320, 240, image::Luma([128]));
    let r = p.run(FrameInput::Image(&blank), &mut NoObserver).unwrap();
    assert!(r.detections.is_empty());
    assert_eq!(r.stats.segments, 0);
    assert_eq!(r.stats.centers, 0);
    assert_eq!((r.width, r.height), (320, 240));
}
