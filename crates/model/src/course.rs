//! A downhill course: a profile of straight segments of given slope and length, joined by
//! circular arcs of one radius, as the surface path the traverse is measured along.
//!
//! World frame of a course: x horizontal and downhill, y to the left, z up; the path starts at
//! the origin and descends in the x-z plane. Segment lengths are those of the unrounded
//! polyline (what a surveyor would give); each junction replaces the corner by an arc tangent
//! to both segments, which shortens the path by `2 T - R |delta|` per junction (`T = R tan
//! (|delta| / 2)`). Every distance the traverse reports is measured along this rounded path.

use nalgebra::{Rotation3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// Largest slope a course segment may have, degrees.
pub const MAX_COURSE_SLOPE_DEG: f64 = 45.0;

/// One straight segment of a profile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Segment {
    /// Inclination, degrees, in [0, 45]; the course descends along +x.
    pub slope_deg: f64,
    /// Length along the slope of the unrounded polyline, m (> 0).
    pub length_m: f64,
}

/// A course as a file gives it (plain data; [`Course::new`] validates it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    /// A name for reports.
    #[serde(default = "default_name")]
    pub name: String,
    /// Radius of the arcs that round every junction, m (default 1.0: about one and a half
    /// body lengths, so the belly shell, 0.5 m long, meets a bend of at most 15 degrees
    /// over its own length at a 25 degree change of slope).
    #[serde(default = "default_junction_radius")]
    pub junction_radius_m: f64,
    /// Width across the slope, m (default 8: a crater wall is wide, and the slider, which
    /// nobody steers, drifted 1.7 m sideways over the 16 m of the default course).
    #[serde(default = "default_width")]
    pub width_m: f64,
    /// The segments, from the top down.
    #[serde(rename = "segment")]
    pub segments: Vec<Segment>,
}

fn default_name() -> String {
    "course".into()
}
fn default_junction_radius() -> f64 {
    1.0
}
fn default_width() -> f64 {
    8.0
}

impl Profile {
    /// The default crater wall: a level rim, slopes that steepen to 35 degrees and flatten
    /// towards the floor.
    pub fn crater_wall() -> Self {
        let segments = [
            (0.0, 2.0),
            (10.0, 3.0),
            (25.0, 4.0),
            (35.0, 4.0),
            (20.0, 3.0),
            (5.0, 3.0),
        ]
        .map(|(slope_deg, length_m)| Segment {
            slope_deg,
            length_m,
        })
        .to_vec();
        Self {
            name: "crater wall".into(),
            junction_radius_m: default_junction_radius(),
            width_m: default_width(),
            segments,
        }
    }
}

/// A profile that cannot make a course; the message names the segment and what is allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CourseError {
    /// A profile with no segment.
    #[error(
        "the profile has no segment; give at least one [[segment]] with slope_deg and length_m"
    )]
    Empty,
    /// A segment's slope is out of range.
    #[error(
        "segment {index}: slope_deg = {value} is invalid; allowed: 0 to {MAX_COURSE_SLOPE_DEG} degrees"
    )]
    Slope {
        /// The segment, counted from 1.
        index: usize,
        /// Its slope.
        value: f64,
    },
    /// A segment's length is not positive.
    #[error("segment {index}: length_m = {value} is invalid; allowed: a positive length in m")]
    Length {
        /// The segment, counted from 1.
        index: usize,
        /// Its length.
        value: f64,
    },
    /// A segment too short for the arcs at its two ends.
    #[error(
        "segment {index}: length_m = {length} is too short for its rounded junctions, which take {needed:.3} m of it at junction_radius_m = {radius}; allowed: a longer segment or a smaller radius"
    )]
    TooShort {
        /// The segment, counted from 1.
        index: usize,
        /// Its length.
        length: f64,
        /// The length its arcs take.
        needed: f64,
        /// The junction radius.
        radius: f64,
    },
    /// A bad profile-wide field.
    #[error("{field} = {value} is invalid; allowed: {allowed}")]
    Field {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What is accepted.
        allowed: &'static str,
    },
}

/// One piece of the rounded path, in the x-z plane.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Piece {
    /// A straight piece from `start` at inclination `angle` (rad, descending).
    Line {
        start: Vector2<f64>,
        angle: f64,
        length: f64,
    },
    /// An arc from inclination `from` to `to` (rad) about `centre`.
    Arc {
        centre: Vector2<f64>,
        radius: f64,
        from: f64,
        to: f64,
    },
}

impl Piece {
    fn length(&self) -> f64 {
        match *self {
            Piece::Line { length, .. } => length,
            Piece::Arc {
                radius, from, to, ..
            } => radius * (to - from).abs(),
        }
    }

    /// Point and inclination at `u` metres into the piece.
    fn at(&self, u: f64) -> (Vector2<f64>, f64) {
        match *self {
            Piece::Line {
                start,
                angle,
                length,
            } => {
                let u = u.clamp(0.0, length);
                (start + u * direction(angle), angle)
            }
            Piece::Arc {
                centre,
                radius,
                from,
                to,
            } => {
                let span = to - from;
                let fraction = if span == 0.0 {
                    0.0
                } else {
                    (u / (radius * span.abs())).clamp(0.0, 1.0)
                };
                let angle = from + fraction * span;
                (centre + radius * arc_radial(angle, span > 0.0), angle)
            }
        }
    }

    /// Distance along the piece of the point closest to `p`, and that distance squared.
    fn closest(&self, p: &Vector2<f64>) -> (f64, f64) {
        match *self {
            Piece::Line {
                start,
                angle,
                length,
            } => {
                let u = (p - start).dot(&direction(angle)).clamp(0.0, length);
                (u, (start + u * direction(angle) - p).norm_squared())
            }
            Piece::Arc {
                centre,
                radius,
                from,
                to,
            } => {
                let span = to - from;
                let convex = span > 0.0;
                let r = p - centre;
                // The inclination whose radial direction points at p, then clamped to the arc.
                let radial_angle = r.y.atan2(r.x);
                let angle = if convex {
                    std::f64::consts::FRAC_PI_2 - radial_angle
                } else {
                    -std::f64::consts::FRAC_PI_2 - radial_angle
                };
                let (lo, hi) = (from.min(to), from.max(to));
                let angle = wrap_near(angle, 0.5 * (lo + hi)).clamp(lo, hi);
                let u = radius * (angle - from).abs();
                let q = centre + radius * arc_radial(angle, convex);
                (u, (q - p).norm_squared())
            }
        }
    }
}

/// Unit direction of travel at inclination `angle` (descending along +x).
fn direction(angle: f64) -> Vector2<f64> {
    Vector2::new(angle.cos(), -angle.sin())
}

/// Unit surface normal (upwards) at inclination `angle`.
fn normal(angle: f64) -> Vector2<f64> {
    Vector2::new(angle.sin(), angle.cos())
}

/// Unit vector from an arc's centre to its point at inclination `angle`: the centre lies
/// below the surface on a convex bend (slope steepening) and above it on a concave one.
fn arc_radial(angle: f64, convex: bool) -> Vector2<f64> {
    if convex {
        normal(angle)
    } else {
        -normal(angle)
    }
}

fn wrap_near(angle: f64, reference: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    angle - tau * ((angle - reference) / tau).round()
}

/// A point of the surface path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// Distance along the rounded path from its start, m.
    pub arclength: f64,
    /// The point, world frame (y = 0), m.
    pub position: Vector3<f64>,
    /// Local inclination, rad.
    pub slope_rad: f64,
}

impl SurfacePoint {
    /// Rotation from the local surface frame (x downhill along the surface, z along its
    /// normal) to the world frame: a ramp of the local slope.
    pub fn rotation(&self) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Vector3::y_axis(), self.slope_rad)
    }

    /// Outward surface normal, world frame.
    pub fn normal(&self) -> Vector3<f64> {
        self.rotation() * Vector3::z()
    }
}

/// A validated course: its profile and the rounded path.
#[derive(Clone, Debug, PartialEq)]
pub struct Course {
    profile: Profile,
    pieces: Vec<Piece>,
    /// Arclength at which each piece starts; one more entry, the total length, at the end.
    starts: Vec<f64>,
    /// Arclength of each profile segment's start (the middle of the arc before it) and, last,
    /// the end of the path.
    segment_starts: Vec<f64>,
}

impl Course {
    /// Validates `profile` and builds its rounded path.
    pub fn new(profile: Profile) -> Result<Self, CourseError> {
        check_profile(&profile)?;
        let radius = profile.junction_radius_m;
        let angles: Vec<f64> = profile
            .segments
            .iter()
            .map(|s| s.slope_deg.to_radians())
            .collect();
        let n = angles.len();
        // Tangent length of each junction (between segment j-1 and j), j = 1..n.
        let tangent: Vec<f64> = (0..=n)
            .map(|j| {
                if j == 0 || j == n {
                    0.0
                } else {
                    radius * (0.5 * (angles[j] - angles[j - 1]).abs()).tan()
                }
            })
            .collect();
        for (i, segment) in profile.segments.iter().enumerate() {
            let needed = tangent[i] + tangent[i + 1];
            if needed > segment.length_m {
                return Err(CourseError::TooShort {
                    index: i + 1,
                    length: segment.length_m,
                    needed,
                    radius,
                });
            }
        }
        let mut pieces = Vec::with_capacity(2 * n);
        let mut segment_starts = Vec::with_capacity(n + 1);
        let mut corner = Vector2::zeros();
        let mut s = 0.0;
        segment_starts.push(0.0);
        for i in 0..n {
            let a = angles[i];
            let start = corner + tangent[i] * direction(a);
            let length = profile.segments[i].length_m - tangent[i] - tangent[i + 1];
            pieces.push(Piece::Line {
                start,
                angle: a,
                length,
            });
            s += length;
            corner += profile.segments[i].length_m * direction(a);
            if i + 1 < n && angles[i + 1] != a {
                let b = angles[i + 1];
                let convex = b > a;
                let arc_start = corner - tangent[i + 1] * direction(a);
                let centre = arc_start - radius * arc_radial(a, convex);
                let arc = Piece::Arc {
                    centre,
                    radius,
                    from: a,
                    to: b,
                };
                segment_starts.push(s + 0.5 * arc.length());
                s += arc.length();
                pieces.push(arc);
            } else if i + 1 < n {
                segment_starts.push(s);
            }
        }
        segment_starts.push(s);
        let mut starts = Vec::with_capacity(pieces.len() + 1);
        let mut acc = 0.0;
        for piece in &pieces {
            starts.push(acc);
            acc += piece.length();
        }
        starts.push(acc);
        Ok(Self {
            profile,
            pieces,
            starts,
            segment_starts,
        })
    }

    /// The profile it was built from.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Length of the rounded path, m.
    pub fn length(&self) -> f64 {
        *self.starts.last().unwrap_or(&0.0)
    }

    /// Width across the slope, m.
    pub fn width(&self) -> f64 {
        self.profile.width_m
    }

    /// The surface point `arclength` metres along the path (clamped to the path).
    pub fn at(&self, arclength: f64) -> SurfacePoint {
        let s = arclength.clamp(0.0, self.length());
        let k = self
            .starts
            .partition_point(|&start| start <= s)
            .saturating_sub(1)
            .min(self.pieces.len() - 1);
        let (p, angle) = self.pieces[k].at(s - self.starts[k]);
        SurfacePoint {
            arclength: s,
            position: Vector3::new(p.x, 0.0, p.y),
            slope_rad: angle,
        }
    }

    /// The surface point closest to the world point `p` (its y ignored): where along the path
    /// a body at `p` is.
    pub fn locate(&self, p: &Vector3<f64>) -> SurfacePoint {
        let q = Vector2::new(p.x, p.z);
        let mut best = (f64::INFINITY, 0.0);
        for (k, piece) in self.pieces.iter().enumerate() {
            let (u, d2) = piece.closest(&q);
            if d2 < best.0 {
                best = (d2, self.starts[k] + u);
            }
        }
        self.at(best.1)
    }

    /// Height of the surface above a world point's x (the path is a function of x: every slope
    /// is below 90 degrees), m.
    pub fn height_at_x(&self, x: f64) -> f64 {
        // Bisection on the arclength: x grows strictly along the path.
        let (mut lo, mut hi) = (0.0, self.length());
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if self.at(mid).position.x < x {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        self.at(0.5 * (lo + hi)).position.z
    }

    /// Arclength at which profile segment `index` (from 0) begins: the middle of the arc that
    /// joins it to the segment before (0 for the first).
    pub fn segment_start(&self, index: usize) -> f64 {
        self.segment_starts[index.min(self.segment_starts.len() - 1)]
    }

    /// The profile segment (from 0) that the path point at `arclength` belongs to.
    pub fn segment_at(&self, arclength: f64) -> usize {
        let n = self.profile.segments.len();
        self.segment_starts[..n]
            .partition_point(|&start| start <= arclength)
            .saturating_sub(1)
    }

    /// Path arclengths at which to sample the surface so that no chord strays more than
    /// `tolerance` m from an arc: every piece's ends and enough points inside each arc.
    pub fn sample_arclengths(&self, tolerance: f64) -> Vec<f64> {
        let mut out = vec![0.0];
        for (k, piece) in self.pieces.iter().enumerate() {
            let steps = match *piece {
                Piece::Line { .. } => 1,
                Piece::Arc {
                    radius, from, to, ..
                } => {
                    // Sagitta of a chord spanning angle phi: R (1 - cos(phi / 2)).
                    let phi_max = 2.0 * (1.0 - tolerance / radius).clamp(-1.0, 1.0).acos();
                    ((to - from).abs() / phi_max.max(1e-6)).ceil().max(1.0) as usize
                }
            };
            for j in 1..=steps {
                out.push(self.starts[k] + piece.length() * j as f64 / steps as f64);
            }
        }
        out
    }
}

fn check_profile(profile: &Profile) -> Result<(), CourseError> {
    if profile.segments.is_empty() {
        return Err(CourseError::Empty);
    }
    let radius = profile.junction_radius_m;
    if !(radius.is_finite() && radius > 0.0 && radius <= 10.0) {
        return Err(CourseError::Field {
            field: "junction_radius_m",
            value: radius,
            allowed: "0 < radius <= 10 m",
        });
    }
    let width = profile.width_m;
    if !(width.is_finite() && (1.0..=20.0).contains(&width)) {
        return Err(CourseError::Field {
            field: "width_m",
            value: width,
            allowed: "1 to 20 m",
        });
    }
    for (i, segment) in profile.segments.iter().enumerate() {
        let slope = segment.slope_deg;
        if !(slope.is_finite() && (0.0..=MAX_COURSE_SLOPE_DEG).contains(&slope)) {
            return Err(CourseError::Slope {
                index: i + 1,
                value: slope,
            });
        }
        let length = segment.length_m;
        if !(length.is_finite() && length > 0.0 && length <= 1000.0) {
            return Err(CourseError::Length {
                index: i + 1,
                value: length,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn crater() -> Course {
        Course::new(Profile::crater_wall()).expect("the default profile is valid")
    }

    #[test]
    fn the_path_is_continuous_and_tangent_at_every_junction() {
        let course = crater();
        let ds = 1e-6;
        let n = 20_000;
        for k in 1..n {
            let s = course.length() * k as f64 / n as f64;
            let (a, b) = (course.at(s - ds), course.at(s + ds));
            let gap = (b.position - a.position).norm();
            assert!((gap - 2.0 * ds).abs() < 1e-9, "jump of {gap} m at s = {s}");
            // Tangent continuity: the chord's inclination equals the local slope.
            let chord = b.position - a.position;
            let incline = (-chord.z).atan2(chord.x);
            assert!(
                (incline - course.at(s).slope_rad).abs() < 1e-4,
                "kink at {s}"
            );
        }
    }

    #[test]
    fn rounding_shortens_each_junction_by_the_arc_formula() {
        let course = crater();
        let profile = course.profile();
        let r = profile.junction_radius_m;
        let polyline: f64 = profile.segments.iter().map(|s| s.length_m).sum();
        let saved: f64 = profile
            .segments
            .windows(2)
            .map(|w| {
                let delta = (w[1].slope_deg - w[0].slope_deg).to_radians().abs();
                2.0 * r * (0.5 * delta).tan() - r * delta
            })
            .sum();
        assert!((course.length() - (polyline - saved)).abs() < 1e-12);
        // The end point is where the unrounded polyline ends.
        let end = profile.segments.iter().fold(Vector2::zeros(), |p, s| {
            p + s.length_m * direction(s.slope_deg.to_radians())
        });
        let last = course.at(course.length()).position;
        assert!((last.x - end.x).abs() < 1e-12 && (last.z - end.y).abs() < 1e-12);
    }

    #[test]
    fn a_point_above_the_surface_is_located_at_its_foot() {
        let course = crater();
        for k in 0..200 {
            let s = course.length() * (k as f64 + 0.5) / 200.0;
            let point = course.at(s);
            let above = point.position + 0.3 * point.normal() + Vector3::new(0.0, 0.7, 0.0);
            let found = course.locate(&above);
            assert!(
                (found.arclength - s).abs() < 1e-9,
                "{s} -> {}",
                found.arclength
            );
            assert!((course.height_at_x(point.position.x) - point.position.z).abs() < 1e-9);
        }
    }

    #[test]
    fn segments_are_found_by_arclength() {
        let course = crater();
        assert_eq!(course.segment_at(0.5), 0);
        assert_eq!(course.segment_at(course.length() - 0.1), 5);
        for i in 0..6 {
            let mid = 0.5 * (course.segment_start(i) + course.segment_start(i + 1));
            assert_eq!(course.segment_at(mid), i);
            let slope = course.at(mid).slope_rad.to_degrees();
            assert!((slope - course.profile().segments[i].slope_deg).abs() < 1e-9);
        }
    }

    #[test]
    fn samples_follow_the_arcs_within_the_tolerance() {
        let course = crater();
        let samples = course.sample_arclengths(1e-4);
        for w in samples.windows(2) {
            let (a, b) = (course.at(w[0]).position, course.at(w[1]).position);
            let mid = course.at(0.5 * (w[0] + w[1])).position;
            let chord_mid = 0.5 * (a + b);
            assert!((mid - chord_mid).norm() <= 1.01e-4, "sagitta too large");
        }
    }

    #[test]
    fn bad_profiles_name_the_segment() {
        let mut p = Profile::crater_wall();
        p.segments[2].slope_deg = 50.0;
        assert_eq!(
            Course::new(p).unwrap_err(),
            CourseError::Slope {
                index: 3,
                value: 50.0
            }
        );
        let mut p = Profile::crater_wall();
        p.segments[4].length_m = 0.0;
        assert!(matches!(
            Course::new(p),
            Err(CourseError::Length { index: 5, .. })
        ));
        let mut p = Profile::crater_wall();
        p.segments[1].length_m = 0.2;
        let err = Course::new(p).unwrap_err();
        assert!(
            matches!(err, CourseError::TooShort { index: 2, .. }),
            "{err}"
        );
        assert!(err.to_string().starts_with("segment 2:"));
        let p = Profile {
            segments: vec![],
            ..Profile::crater_wall()
        };
        assert_eq!(Course::new(p).unwrap_err(), CourseError::Empty);
    }
}
