//! Sect. 3, step 4: the contour estimate of a hypothesis — the source segments of the best
//! particles' centers, in walk order — cleaned and completed by the placed model outline.
//!
//! Departure: the walk only visits pairs of symmetric segments, so the outline's ends (a
//! bottle's base, a swan's beak) are never source segments; and a walk may step on a
//! distractor between the sides. A walk segment is kept when it lies along the placed outline
//! (within `detection.contour_walk_tolerance`, 2.5 verification tolerances, orientation
//! matching); a segment the walk did not visit joins when it lies along the outline within
//! `detection.contour_tolerance` (the tolerance). Either must lie along for
//! `detection.contour_along` of its length and joins cut to that part; of two pieces side
//! by side along one stretch, the one farther from the outline goes
//! (`detection.contour_exclusive`). The outline is taken as
//! the elastic verification bent it (each arc at its best shift) and traced onto the edges
//! ([`super::trace`]). The contour is ordered
//! along the outline; the segments along a mask's hole borders (a mug handle's inner side)
//! follow. Where a line drawing stops short of closing the object (its free line
//! ends: a giraffe's legs cut off), the contour is followed on along the image's segments
//! ([`super::open_ends`]), and the box takes them in.

use super::Detection;
use super::detect::FrameData;
use super::elastic::Bent;
use super::open_ends::beyond_open_ends;
use super::outline::Outline;
use super::region::ColourModel;
use super::trace::{Trace, trace};
use super::verify::{Verdict, bbox_of};
use crate::filter::Walk;
use crate::model::ShapeModel;
use crate::params::{BoxFrom, DetectionParams, Params};
use crate::segments::Segment;

/// Samples per segment when testing whether it lies along the outline.
const ALONG_SAMPLES: usize = 9;

/// Where a segment meets the placed outline: its samples (ends and seven between) each lie
/// within `tol` of an outline point of matching orientation or not; the longest run of
/// consecutive samples that do must span at least `min_along` of the segment's length.
/// Returns the outline index nearest the middle of that run and the segment cut to it (the
/// whole segment when every sample lies along): a segment that overshoots a bottle's corner,
/// or runs on from the outline into clutter, joins the contour without the part that does
/// not lie along. (`detection.contour_along`: 0.875, every sample but one end's, gave an ETHZ
/// boundary precision / recall of 0.789 / 0.674; 0.6 gives 0.785 / 0.711 with the same
/// detection rates; 0.5 lowers them.)
fn along_outline(
    s: &Segment,
    pts: &[[f64; 2]],
    tans: &[[f64; 2]],
    tol: f64,
    sin_tol: f64,
    min_along: f64,
) -> Option<(usize, Segment)> {
    let d = s.direction();
    let last = ALONG_SAMPLES - 1;
    let at = |k: usize| s.at(k as f64 / last as f64);
    let nearest_along = |q: [f64; 2]| {
        let mut best: Option<(f64, usize)> = None;
        for (i, (p, t)) in pts.iter().zip(tans).enumerate() {
            let dist = (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]);
            if dist <= tol * tol
                && (t[0] * d[1] - t[1] * d[0]).abs() <= sin_tol
                && best.is_none_or(|(b, _)| dist < b)
            {
                best = Some((dist, i));
            }
        }
        best.map(|(_, i)| i)
    };
    let hits: Vec<Option<usize>> = (0..ALONG_SAMPLES).map(|k| nearest_along(at(k))).collect();
    // The longest run of samples along the outline (the first of equal ones).
    let (mut run, mut start) = ((0usize, 0usize), 0usize);
    // A sentinel miss after the last sample closes the final run.
    for (k, hit) in hits.iter().chain([&None]).enumerate() {
        if hit.is_some() {
            continue;
        }
        if k - start > run.1 - run.0 {
            run = (start, k);
        }
        start = k + 1;
    }
    let (r0, r1) = run;
    // The run's length in sample steps, against the share asked (rounding aside).
    if ((r1 - r0) as f64 - 1.0) < min_along * last as f64 - 1e-9 {
        return None;
    }
    let mid = hits[(r0 + r1 - 1) / 2]?;
    let piece = if r0 == 0 && r1 == ALONG_SAMPLES {
        *s
    } else {
        Segment {
            a: at(r0),
            b: at(r1 - 1),
            ..*s
        }
    };
    Some((mid, piece))
}

/// Colours decide between grouped pieces `(outline index, segment, piece)`: every piece of
/// `chosen` whose `separation` is below `drop` leaves it, then the `near` candidates whose
/// separation is at least `join` (and `drop`) join it (none when `join` is 0). Each piece's
/// separation is read once.
fn by_colour(
    chosen: &mut Vec<(usize, usize, Segment)>,
    near: Vec<(usize, usize, Segment)>,
    separation: impl Fn(&Segment) -> f64,
    drop: f64,
    join: f64,
) {
    chosen.retain(|(_, _, p)| separation(p) >= drop);
    if join > 0.0 {
        let least = join.max(drop);
        chosen.extend(near.into_iter().filter(|(_, _, p)| separation(p) >= least));
    }
}

/// The segments not in `taken` that lie along the placed curve `pts` (unit tangents
/// `tans`) within `tau`: `(curve index of the piece's middle, segment, its piece along)`.
fn along_curve(
    fd: &FrameData<'_>,
    pts: &[[f64; 2]],
    tans: &[[f64; 2]],
    tau: f64,
    sin_tol: f64,
    min_along: f64,
    taken: &[(usize, usize, Segment)],
) -> Vec<(usize, usize, Segment)> {
    let mut near: Vec<usize> = Vec::new();
    for q in pts {
        fd.grid.near(*q, tau, |s| near.push(s));
    }
    near.sort_unstable();
    near.dedup();
    near.into_iter()
        .filter(|s| !taken.iter().any(|&(_, c, _)| c == *s))
        .filter_map(|s| {
            along_outline(&fd.segments[s], pts, tans, tau, sin_tol, min_along)
                .map(|(i, piece)| (i, s, piece))
        })
        .collect()
}

/// One edge per stretch of the outline (`detection.contour_exclusive`): each point of the
/// traced outline `pts` is owned by the nearest of the `chosen` pieces that it projects
/// inside of within `cover`; a piece owning less than `share` of the points that project
/// inside it is dropped (a second edge beside the one the outline was traced onto: a label's
/// edge just inside a bottle's side, a rim's double edge). A piece no point projects inside
/// (shorter than the points' spacing) stays; `share` 0 keeps every piece.
fn exclusive(chosen: &mut Vec<(usize, usize, Segment)>, pts: &[[f64; 2]], cover: f64, share: f64) {
    if share <= 0.0 || chosen.len() < 2 {
        return;
    }
    let mut alongside = vec![0usize; chosen.len()];
    let mut owned = vec![0usize; chosen.len()];
    for &q in pts {
        let mut best: Option<(f64, usize)> = None;
        for (k, (_, _, piece)) in chosen.iter().enumerate() {
            let u = piece.project(q);
            if !(0.0..=1.0).contains(&u) {
                continue;
            }
            // Its foot lies on the piece: the distance to the piece (plain sqrt, as
            // `centers::point_segment_distance` takes it).
            let f = piece.at(u);
            let d = ((f[0] - q[0]) * (f[0] - q[0]) + (f[1] - q[1]) * (f[1] - q[1])).sqrt();
            if d <= cover {
                alongside[k] += 1;
                if best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, k));
                }
            }
        }
        if let Some((_, k)) = best {
            owned[k] += 1;
        }
    }
    let mut k = 0;
    chosen.retain(|_| {
        let keep = owned[k] as f64 >= share * alongside[k] as f64;
        k += 1;
        keep
    });
}

/// Index of the point of `pts` nearest to `q` (0 when `pts` is empty).
fn nearest(pts: &[[f64; 2]], q: [f64; 2]) -> usize {
    (0..pts.len())
        .min_by(|&a, &b| {
            let d = |k: usize| (pts[k][0] - q[0]).hypot(pts[k][1] - q[1]);
            d(a).total_cmp(&d(b))
        })
        .unwrap_or(0)
}

/// Builds the detection of one hypothesis, along its outline as its elastic fit bends it:
/// the outline traced onto the edges (`traced`), the walk's and the image's segments
/// grouped along it (`Band::group`), those along the shape's holes (`Band::holes`) and
/// beyond the drawing's free line ends (`beyond_open_ends`), and the box they make.
pub fn detection(
    fd: &FrameData<'_>,
    model: &ShapeModel,
    bent: &Bent,
    walks: &[(usize, Walk)],
    verdict: &Verdict,
    score: f64,
    p: &Params,
) -> Detection {
    let d = &p.detection;
    let sin_tol = d.orientation_tolerance_deg.to_radians().sin();
    let offset = colour_offset(d, bent.tau);
    let (colours, pts) = traced(fd, bent, sin_tol, offset, p);
    let band = Band {
        fd,
        pts: &pts,
        tans: &bent.tans,
        tau: bent.tau,
        colour_offset: offset,
        sin_tol,
        walk_tol: d.contour_walk_tolerance * bent.tau,
        tol: d.contour_tolerance * bent.tau,
        min_along: d.contour_along,
    };
    // Walk segments, in walk order, and the walk's poses.
    let mut walked: Vec<usize> = Vec::new();
    let mut skeleton = Vec::new();
    for (_, w) in walks {
        for n in &w.nodes {
            if let Some(c) = n.center {
                skeleton.push(n.pose);
                for s in fd.centers[c as usize].segs {
                    if !walked.contains(&s) {
                        walked.push(s);
                    }
                }
            }
        }
    }
    let mut chosen = band.group(&walked, colours.as_ref(), p);
    // The hole borders and the free line ends move with the arc of the outline point
    // nearest to them.
    let shifted = |q: [f64; 2]| {
        let i = nearest(&bent.rigid, q);
        [
            q[0] + bent.pts[i][0] - bent.rigid[i][0],
            q[1] + bent.pts[i][1] - bent.rigid[i][1],
        ]
    };
    band.holes(model, verdict, bent.rigid.len(), &shifted, &mut chosen);
    let mut segments: Vec<Segment> = chosen.iter().map(|&(_, _, piece)| piece).collect();
    let beyond = beyond_open_ends(
        fd,
        model,
        verdict,
        (band.tau, band.sin_tol),
        &shifted,
        &chosen,
        p,
    );
    segments.extend(beyond.iter().map(|&s| fd.segments[s]));
    let bbox = detection_box(fd, d.bbox, bent.bbox, &segments, &beyond);
    Detection {
        model: model.name.clone(),
        score,
        bbox,
        segments,
        skeleton,
        evidence: Default::default(),
    }
}

/// A detection's box (`detection.bbox`): the bent outline's box `ob`, the grouped
/// `segments` (which hold the ones followed `beyond` the free line ends too), or both,
/// clipped to the image (the object's part outside is not seen).
fn detection_box(
    fd: &FrameData<'_>,
    from: BoxFrom,
    ob: [f64; 4],
    segments: &[Segment],
    beyond: &[usize],
) -> [f64; 4] {
    let grouped = segments.iter().flat_map(|s| [s.a, s.b]);
    let outline = [[ob[0], ob[1]], [ob[2], ob[3]]].into_iter();
    let ends: Vec<[f64; 2]> = match from {
        BoxFrom::Contour if !segments.is_empty() => grouped.collect(),
        BoxFrom::OutlineAndContour => outline.chain(grouped).collect(),
        // (A contour of no segments has the outline's box.)
        BoxFrom::Outline | BoxFrom::Contour => outline
            .chain(
                beyond
                    .iter()
                    .flat_map(|&s| [fd.segments[s].a, fd.segments[s].b]),
            )
            .collect(),
    };
    let bbox = bbox_of(&ends);
    let (w, h) = (fd.width as f64, fd.height as f64);
    [
        bbox[0].clamp(0.0, w),
        bbox[1].clamp(0.0, h),
        bbox[2].clamp(0.0, w),
        bbox[3].clamp(0.0, h),
    ]
}

/// The bent outline traced onto the edges ([`super::trace`]), with the colour model of its
/// region against its surround on a colour frame when the trace or the contour's colour
/// rules use it: there the trace weighs each edge by how well it separates those colours
/// (`detection.trace_colour`), read `offset` px to either side of it.
fn traced<'a>(
    fd: &FrameData<'a>,
    bent: &Bent,
    sin_tol: f64,
    offset: f64,
    p: &Params,
) -> (Option<ColourModel<'a>>, Vec<[f64; 2]>) {
    let d = &p.detection;
    let ob = bent.bbox;
    let by_colours =
        d.trace_colour > 0.0 || d.contour_colour_drop > 0.0 || d.contour_colour_join > 0.0;
    let colours = fd.colour.filter(|_| by_colours).and_then(|c| {
        let ring = d.region_ring * (ob[2] - ob[0]).hypot(ob[3] - ob[1]);
        ColourModel::of(c, &bent.pts, ring, d.region_cells)
    });
    let separating = colours.as_ref().filter(|_| d.trace_colour > 0.0).map(|m| {
        move |q: [f64; 2], n: [f64; 2]| {
            1.0 - d.trace_colour + d.trace_colour * m.separation(q, n, offset, d.trace_colour_ratio)
        }
    });
    let weight = separating
        .as_ref()
        .map(|f| f as &dyn Fn([f64; 2], [f64; 2]) -> f64);
    let pts = trace(
        fd.grid,
        &bent.pts,
        &bent.tans,
        bent.tau,
        sin_tol,
        &Trace::of(d),
        weight,
    );
    (colours, pts)
}

/// How far to either side of an edge its colours are read (`detection.trace_colour_offset`
/// tolerances, at least 1.5 px).
fn colour_offset(d: &DetectionParams, tau: f64) -> f64 {
    (d.trace_colour_offset * tau).max(1.5)
}

/// The traced outline and the distances within which segments are grouped along it.
struct Band<'a> {
    fd: &'a FrameData<'a>,
    pts: &'a [[f64; 2]],
    tans: &'a [[f64; 2]],
    /// The verification tolerance at the placement's size.
    tau: f64,
    /// How far to either side of an edge its colours are read ([`colour_offset`]).
    colour_offset: f64,
    sin_tol: f64,
    /// The walk's segments lie along within this (`detection.contour_walk_tolerance`).
    walk_tol: f64,
    /// The image's other segments within this (`detection.contour_tolerance`).
    tol: f64,
    min_along: f64,
}

impl Band<'_> {
    /// The pieces `(outline index, segment, piece along)` grouped along the traced outline,
    /// in outline order: the `walked` segments that lie along it, the image's other segments
    /// that lie closer, sorted by colour on a colour frame (`detection.contour_colour_*`),
    /// then one edge per stretch ([`exclusive`]).
    fn group(
        &self,
        walked: &[usize],
        colours: Option<&ColourModel<'_>>,
        p: &Params,
    ) -> Vec<(usize, usize, Segment)> {
        let d = &p.detection;
        let tau = self.tau;
        let (fd, pts, tans) = (self.fd, self.pts, self.tans);
        let mut chosen: Vec<(usize, usize, Segment)> = Vec::new();
        for &s in walked {
            if let Some((i, piece)) = along_outline(
                &fd.segments[s],
                pts,
                tans,
                self.walk_tol,
                self.sin_tol,
                self.min_along,
            ) {
                chosen.push((i, s, piece));
            }
        }
        let more = along_curve(
            fd,
            pts,
            tans,
            self.tol,
            self.sin_tol,
            self.min_along,
            &chosen,
        );
        chosen.extend(more);
        if let Some(m) = colours {
            let near = if d.contour_colour_join > 0.0 {
                let reach = d.contour_colour_tolerance * tau;
                along_curve(fd, pts, tans, reach, self.sin_tol, self.min_along, &chosen)
            } else {
                Vec::new()
            };
            let offset = self.colour_offset;
            by_colour(
                &mut chosen,
                near,
                |s| m.mean_separation(s, offset, d.trace_colour_ratio),
                d.contour_colour_drop,
                d.contour_colour_join,
            );
        }
        exclusive(
            &mut chosen,
            pts,
            self.walk_tol.max(self.tol),
            d.contour_exclusive,
        );
        chosen.sort_unstable_by_key(|&(i, s, _)| (i, s));
        chosen
    }

    /// Appends the segments along the borders of the shape's holes (a mug handle's inner
    /// side), each hole sampled at the outline's spacing (`outline_len` points over the
    /// model's height) and each point `shifted` with the bent outline: their segments follow
    /// the outer contour's.
    fn holes(
        &self,
        model: &ShapeModel,
        verdict: &Verdict,
        outline_len: usize,
        shifted: &dyn Fn([f64; 2]) -> [f64; 2],
        chosen: &mut Vec<(usize, usize, Segment)>,
    ) {
        let step = model.height / outline_len.max(1) as f64;
        for hole in &model.holes {
            let length: f64 = (0..hole.len())
                .map(|i| {
                    let (a, b) = (hole[i], hole[(i + 1) % hole.len()]);
                    (b[0] - a[0]).hypot(b[1] - a[1])
                })
                .sum();
            let n = (length / step).ceil() as usize;
            let (hp, ht) =
                Outline::along(std::slice::from_ref(hole), true, n).place(&verdict.placement);
            let hp: Vec<[f64; 2]> = hp.into_iter().map(shifted).collect();
            let mut inner = along_curve(
                self.fd,
                &hp,
                &ht,
                self.tol,
                self.sin_tol,
                self.min_along,
                chosen,
            );
            inner.sort_unstable_by_key(|&(i, s, _)| (i, s));
            chosen.extend(inner);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_segment_along_the_outline_is_kept_whole_cut_at_an_overshoot_or_left_out() {
        // The outline: the vertical line x = 100, y 0..80, sampled every pixel.
        let pts: Vec<[f64; 2]> = (0..=80).map(|y| [100.0, y as f64]).collect();
        let tans = vec![[0.0, 1.0]; pts.len()];
        let sin_tol = 30f64.to_radians().sin();
        let along = |s: Segment, min: f64| along_outline(&s, &pts, &tans, 3.0, sin_tol, min);
        // Wholly along: kept as it is, indexed at its middle, whatever the share asked.
        let whole = Segment::new([101.0, 10.0], [101.0, 50.0]);
        assert_eq!(along(whole, 1.0), Some((30, whole)));
        assert_eq!(along(whole, 0.6), Some((30, whole)));
        // Overshooting the outline's end by an eighth: cut at its last sample along.
        let (i, piece) = along(Segment::new([100.0, 40.0], [100.0, 88.0]), 0.875).expect("kept");
        assert_eq!((piece.a, piece.b), ([100.0, 40.0], [100.0, 82.0]));
        assert_eq!(i, 58, "the middle of its eight samples along (y = 58)");
        // Along for five of its eight sample steps (y 50..80 of 50..98): kept, cut to them,
        // when 0.6 of its length must lie along; left out when 0.875 must.
        let (i, piece) = along(Segment::new([100.0, 50.0], [100.0, 98.0]), 0.6).expect("kept");
        assert_eq!((piece.a, piece.b), ([100.0, 50.0], [100.0, 80.0]));
        assert_eq!(i, 62, "the middle of its six samples along (y = 62)");
        assert_eq!(
            along(Segment::new([100.0, 50.0], [100.0, 98.0]), 0.875),
            None
        );
        // Half along (the rest runs on past the end), across, or beside: left out.
        assert_eq!(
            along(Segment::new([100.0, 60.0], [100.0, 100.0]), 0.6),
            None
        );
        assert_eq!(along(Segment::new([90.0, 40.0], [110.0, 40.0]), 0.6), None);
        assert_eq!(along(Segment::new([110.0, 10.0], [110.0, 50.0]), 0.6), None);
    }

    #[test]
    fn colours_drop_pieces_that_separate_nothing_and_let_far_ones_that_do_join() {
        // The separation a stand-in colour model gives: each segment's by its x.
        let sep = |s: &Segment| match s.a[0] as i64 {
            100 => 0.9, // on the boundary
            104 => 0.1, // a label's edge just inside
            97 => 0.2,  // faint but separating a little
            _ => 0.6,   // the far candidates: 110 and 112
        };
        let chosen = || {
            vec![
                (10, 0, Segment::new([100.0, 0.0], [100.0, 40.0])),
                (30, 1, Segment::new([104.0, 20.0], [104.0, 50.0])),
                (60, 2, Segment::new([97.0, 55.0], [97.0, 70.0])),
            ]
        };
        let near = || {
            vec![
                (80, 3, Segment::new([110.0, 75.0], [110.0, 90.0])),
                (90, 4, Segment::new([112.0, 90.0], [112.0, 99.0])),
            ]
        };
        let ids = |c: &[(usize, usize, Segment)]| c.iter().map(|&(_, s, _)| s).collect::<Vec<_>>();
        let mut c = chosen();
        by_colour(&mut c, near(), sep, 0.15, 0.5);
        assert_eq!(ids(&c), vec![0, 2, 3, 4]);
        // A stricter drop takes the faint one too; a join above the far ones' 0.6 adds none.
        let mut c = chosen();
        by_colour(&mut c, near(), sep, 0.25, 0.7);
        assert_eq!(ids(&c), vec![0]);
        // Both off: as it was.
        let mut c = chosen();
        by_colour(&mut c, near(), sep, 0.0, 0.0);
        assert_eq!(ids(&c), vec![0, 1, 2]);
    }

    #[test]
    fn a_second_edge_beside_the_nearer_one_is_dropped() {
        // The traced outline: x = 100, y = 0 .. 100, a point per pixel.
        let pts: Vec<[f64; 2]> = (0..=100).map(|y| [100.0, y as f64]).collect();
        let pieces = || {
            vec![
                (50, 0, Segment::new([100.5, 10.0], [100.5, 90.0])), // on it
                (50, 1, Segment::new([104.0, 20.0], [104.0, 80.0])), // 4 px inside, beside 0
                (95, 2, Segment::new([99.0, 88.0], [99.0, 99.0])),   // carries it on
                (5, 3, Segment::new([97.0, 2.0], [97.0, 8.0])),      // alone where it runs
                (50, 4, Segment::new([103.0, 50.3], [103.0, 50.6])), // between two points
            ]
        };
        let kept = |share: f64| {
            let mut c = pieces();
            exclusive(&mut c, &pts, 6.0, share);
            c.iter().map(|&(_, s, _)| s).collect::<Vec<_>>()
        };
        // Piece 2 owns y 91 .. 99 of the 12 points it runs alongside (88 .. 99): 9 of 12.
        assert_eq!(kept(0.25), vec![0, 2, 3, 4]);
        assert_eq!(kept(0.8), vec![0, 3, 4]);
        assert_eq!(kept(0.0), vec![0, 1, 2, 3, 4]);
        // Beyond the cover a piece runs alongside nothing and stays.
        let mut far = vec![(50, 7, Segment::new([120.0, 20.0], [120.0, 80.0]))];
        far.extend(pieces().into_iter().take(1));
        exclusive(&mut far, &pts, 6.0, 0.25);
        assert_eq!(far.len(), 2);
    }
}
