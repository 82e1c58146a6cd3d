//! The face planes of a convex hull given as vertices and triangles (what a hull algorithm
//! returns), oriented outward: shared by every body that is a convex polyhedron (the belly
//! shell on the regolith and among the DEM's particles).

use nalgebra::Vector3;

/// The outward plane `(n, c)` of every non-degenerate triangle of the hull `vertices`, so
/// that the inside is `n . x <= c` for every plane (the centroid of the vertices lies inside).
pub fn outward_face_planes(
    vertices: &[Vector3<f64>],
    triangles: &[[u32; 3]],
) -> Vec<(Vector3<f64>, f64)> {
    let centroid = vertices.iter().sum::<Vector3<f64>>() / vertices.len().max(1) as f64;
    triangles
        .iter()
        .filter_map(|t| {
            let [a, b, c] = t.map(|k| vertices[k as usize]);
            let n = (b - a).cross(&(c - a)).try_normalize(1e-14)?;
            let n = if n.dot(&(centroid - a)) > 0.0 { -n } else { n };
            Some((n, n.dot(&a)))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tetrahedrons_planes_face_outward() {
        let v = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.0, 1.0, 0.0),
            Vector3::new(0.0, 0.0, 1.0),
        ];
        // Mixed windings, and one degenerate triangle that is dropped.
        let planes =
            outward_face_planes(&v, &[[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2], [0, 0, 1]]);
        assert_eq!(planes.len(), 4);
        let inside = Vector3::new(0.1, 0.1, 0.1);
        let outside = Vector3::new(1.0, 1.0, 1.0);
        assert!(planes.iter().all(|(n, c)| n.dot(&inside) < *c));
        assert!(planes.iter().any(|(n, c)| n.dot(&outside) > *c));
    }
}
