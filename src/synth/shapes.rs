//! The project's own silhouettes: a bottle, a mug, a swan and an apple-like logo, drawn in code.
//!
//! Shapes live in unit coordinates: the object spans about `y in [-0.5, 0.5]` (height 1), `y`
//! pointing down as in images. A shape is a union of primitives, some of which cut holes.

use serde::{Deserialize, Serialize};

/// A 2D point in unit coordinates.
pub type Pt = [f64; 2];

/// One building block of a silhouette.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Prim {
    /// Rotated ellipse: center, semi-axes, rotation (radians).
    Ellipse { c: Pt, r: Pt, angle: f64 },
    /// Simple polygon (even-odd rule).
    Polygon(Vec<Pt>),
    /// Thick polyline: every point within `radius` of the chain.
    Capsule { pts: Vec<Pt>, radius: f64 },
}

impl Prim {
    /// Whether `p` lies inside the primitive.
    pub fn contains(&self, p: Pt) -> bool {
        match self {
            Prim::Ellipse { c, r, angle } => {
                let (s, co) = angle.sin_cos();
                let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
                let u = co * dx + s * dy;
                let v = -s * dx + co * dy;
                (u / r[0]).powi(2) + (v / r[1]).powi(2) <= 1.0
            }
            Prim::Polygon(pts) => point_in_polygon(p, pts),
            Prim::Capsule { pts, radius } => pts
                .windows(2)
                .any(|w| dist_point_segment(p, w[0], w[1]) <= *radius),
        }
    }
}

/// A primitive added to the shape or cut out of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Part {
    pub prim: Prim,
    /// `true`: the primitive is removed from what the earlier parts built.
    pub subtract: bool,
}

/// A silhouette: parts applied in order (union, or cut where `subtract`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Shape {
    pub name: String,
    pub parts: Vec<Part>,
}

fn add(prim: Prim) -> Part {
    Part {
        prim,
        subtract: false,
    }
}

fn cut(prim: Prim) -> Part {
    Part {
        prim,
        subtract: true,
    }
}

fn ellipse(cx: f64, cy: f64, rx: f64, ry: f64, angle: f64) -> Prim {
    Prim::Ellipse {
        c: [cx, cy],
        r: [rx, ry],
        angle,
    }
}

impl Shape {
    /// Names of the built-in silhouettes.
    pub const BUILTIN: [&'static str; 4] = ["bottle", "mug", "swan", "apple"];

    /// A built-in silhouette by name.
    pub fn builtin(name: &str) -> Option<Shape> {
        let parts = match name {
            "bottle" => vec![add(Prim::Polygon(bottle_outline()))],
            "mug" => vec![
                add(ellipse(0.27, 0.03, 0.2, 0.26, 0.0)),
                cut(ellipse(0.27, 0.03, 0.11, 0.16, 0.0)),
                add(Prim::Polygon(rounded_rect(-0.3, -0.45, 0.27, 0.5, 0.04))),
            ],
            "swan" => vec![
                add(ellipse(0.12, 0.3, 0.38, 0.16, -0.08)),
                add(Prim::Polygon(vec![[0.35, 0.24], [0.62, 0.06], [0.5, 0.34]])),
                add(Prim::Capsule {
                    pts: vec![
                        [-0.18, 0.25],
                        [-0.27, 0.12],
                        [-0.29, -0.02],
                        [-0.24, -0.16],
                        [-0.2, -0.28],
                        [-0.24, -0.39],
                    ],
                    radius: 0.045,
                }),
                add(ellipse(-0.29, -0.41, 0.075, 0.05, 0.2)),
                add(Prim::Polygon(vec![
                    [-0.35, -0.44],
                    [-0.47, -0.38],
                    [-0.35, -0.38],
                ])),
            ],
            "apple" => vec![
                add(ellipse(-0.13, 0.08, 0.28, 0.34, 0.15)),
                add(ellipse(0.13, 0.08, 0.28, 0.34, -0.15)),
                cut(ellipse(0.44, 0.02, 0.13, 0.15, 0.0)),
                cut(ellipse(0.0, -0.3, 0.07, 0.06, 0.0)),
                cut(ellipse(0.0, 0.47, 0.06, 0.05, 0.0)),
                add(ellipse(0.07, -0.41, 0.11, 0.05, -0.8)),
            ],
            _ => return None,
        };
        Some(Shape {
            name: name.to_string(),
            parts,
        })
    }

    /// A filled polygon as a shape (used by tests of the line fitting).
    pub fn polygon(name: &str, pts: Vec<Pt>) -> Shape {
        Shape {
            name: name.to_string(),
            parts: vec![add(Prim::Polygon(pts))],
        }
    }

    /// A filled ellipse as a shape.
    pub fn ellipse(name: &str, rx: f64, ry: f64) -> Shape {
        Shape {
            name: name.to_string(),
            parts: vec![add(ellipse(0.0, 0.0, rx, ry, 0.0))],
        }
    }

    /// Whether `p` (unit coordinates) lies inside the silhouette.
    pub fn contains(&self, p: Pt) -> bool {
        self.parts.iter().fold(false, |inside, part| {
            if part.subtract {
                inside && !part.prim.contains(p)
            } else {
                inside || part.prim.contains(p)
            }
        })
    }
}

/// Bottle profile: body, rounded shoulder, neck, lip; mirrored about x = 0.
fn bottle_outline() -> Vec<Pt> {
    let half_width = |y: f64| -> f64 {
        // y from -0.5 (top of the lip) to 0.5 (bottom).
        if y < -0.44 {
            0.068
        } else if y < -0.2 {
            0.058
        } else if y < 0.0 {
            let t = (y + 0.2) / 0.2; // 0 at the neck, 1 at the body
            0.058 + (0.18 - 0.058) * (0.5 - 0.5 * (std::f64::consts::PI * t).cos())
        } else {
            0.18
        }
    };
    let n = 60;
    let mut right = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let y = -0.5 + i as f64 / n as f64;
        let mut w = half_width(y);
        if y > 0.46 {
            w -= 0.5 * (y - 0.46); // slightly rounded bottom corners
        }
        right.push([w, y]);
    }
    let mut pts = right.clone();
    pts.extend(right.iter().rev().map(|p| [-p[0], p[1]]));
    pts
}

fn rounded_rect(x0: f64, y0: f64, x1: f64, y1: f64, r: f64) -> Vec<Pt> {
    let corners = [
        ([x1 - r, y0 + r], -std::f64::consts::FRAC_PI_2),
        ([x1 - r, y1 - r], 0.0),
        ([x0 + r, y1 - r], std::f64::consts::FRAC_PI_2),
        ([x0 + r, y0 + r], std::f64::consts::PI),
    ];
    let mut pts = Vec::new();
    for (c, a0) in corners {
        for k in 0..=6 {
            let a = a0 + std::f64::consts::FRAC_PI_2 * k as f64 / 6.0;
            pts.push([c[0] + r * a.cos(), c[1] + r * a.sin()]);
        }
    }
    pts
}

/// Even-odd point-in-polygon test.
pub fn point_in_polygon(p: Pt, pts: &[Pt]) -> bool {
    let mut inside = false;
    let n = pts.len();
    for i in 0..n {
        let a = pts[i];
        let b = pts[(i + 1) % n];
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Euclidean distance from `p` to the segment `ab`.
pub fn dist_point_segment(p: Pt, a: Pt, b: Pt) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (qx, qy) = (a[0] + t * dx, a[1] + t * dy);
    ((p[0] - qx).powi(2) + (p[1] - qy).powi(2)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_exist_and_contain_their_center_region() {
        for name in Shape::BUILTIN {
            let s = Shape::builtin(name).unwrap();
            // Some point near the middle is inside, far corners are outside.
            let hit = (-3..=3)
                .flat_map(|i| (-3..=3).map(move |j| [i as f64 * 0.05, j as f64 * 0.05 + 0.2]))
                .any(|p| s.contains(p));
            assert!(hit, "{name} has nothing near its middle");
            assert!(!s.contains([0.9, 0.9]), "{name}");
            assert!(!s.contains([-0.9, -0.9]), "{name}");
        }
        assert!(Shape::builtin("teapot").is_none());
    }

    #[test]
    fn mug_has_a_hole_in_its_handle() {
        let s = Shape::builtin("mug").unwrap();
        assert!(!s.contains([0.33, 0.03]));
        assert!(s.contains([0.43, 0.03]));
        assert!(s.contains([0.0, 0.0]));
    }

    #[test]
    fn polygon_and_segment_helpers() {
        let sq = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(point_in_polygon([0.5, 0.5], &sq));
        assert!(!point_in_polygon([1.5, 0.5], &sq));
        assert!((dist_point_segment([0.5, 1.0], [0.0, 0.0], [1.0, 0.0]) - 1.0).abs() < 1e-12);
        assert!((dist_point_segment([2.0, 0.0], [0.0, 0.0], [1.0, 0.0]) - 1.0).abs() < 1e-12);
    }
}
