//! Triangle meshes and the sphere-triangle contact rule.
//!
//! A sphere touches one mesh feature once. The closest point of each triangle is classified as
//! face, edge or corner; an edge or corner contact counts only on the one triangle that owns the
//! feature (the lowest triangle index sharing it), and only if every triangle sharing that
//! feature also finds it closest, so that a face contact next to a shared edge is never counted
//! again through the neighbour's edge. LIGGGHTS reaches the same end with its active-edge and
//! active-corner flags.

use super::Vec3;
use std::collections::HashMap;
use wetdem_core::geometry::{closest_on_triangle, Feature};

/// An indexed triangle mesh with its edge and corner sharing.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub vertices: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Per triangle and edge: the other triangles sharing that edge.
    edge_sharing: Vec<[Vec<u32>; 3]>,
    /// Per vertex: every triangle using it, ascending.
    vertex_triangles: Vec<Vec<u32>>,
}

impl Mesh {
    /// Builds a mesh from triangle soup (as read from STL), welding bit-identical corners.
    pub fn from_soup(soup: &[[Vec3; 3]]) -> Mesh {
        let mut index: HashMap<[u64; 3], u32> = HashMap::new();
        let mut vertices = Vec::new();
        let mut triangles = Vec::with_capacity(soup.len());
        for tri in soup {
            let mut ids = [0u32; 3];
            for (k, p) in tri.iter().enumerate() {
                // Adding 0.0 folds -0.0 into 0.0 so that both weld.
                let key = [
                    (p.x + 0.0).to_bits(),
                    (p.y + 0.0).to_bits(),
                    (p.z + 0.0).to_bits(),
                ];
                ids[k] = *index.entry(key).or_insert_with(|| {
                    vertices.push(*p);
                    (vertices.len() - 1) as u32
                });
            }
            triangles.push(ids);
        }
        Mesh::new(vertices, triangles)
    }

    pub fn new(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Mesh {
        let mut vertex_triangles = vec![Vec::new(); vertices.len()];
        let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                vertex_triangles[tri[k] as usize].push(t as u32);
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                edges
                    .entry((a.min(b), a.max(b)))
                    .or_default()
                    .push(t as u32);
            }
        }
        let edge_sharing = triangles
            .iter()
            .enumerate()
            .map(|(t, tri)| {
                std::array::from_fn(|k| {
                    let (a, b) = (tri[k], tri[(k + 1) % 3]);
                    edges[&(a.min(b), a.max(b))]
                        .iter()
                        .copied()
                        .filter(|&u| u != t as u32)
                        .collect()
                })
            })
            .collect();
        Mesh {
            vertices,
            triangles,
            edge_sharing,
            vertex_triangles,
        }
    }

    pub fn corners(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|v| self.vertices[v as usize])
    }

    pub fn area(&self, t: usize) -> f64 {
        let [a, b, c] = self.corners(t);
        0.5 * (b - a).cross(&(c - a)).norm()
    }

    pub fn total_area(&self) -> f64 {
        (0..self.triangles.len()).map(|t| self.area(t)).sum()
    }

    /// Triangle soup, for writing STL.
    pub fn soup(&self) -> Vec<[Vec3; 3]> {
        (0..self.triangles.len()).map(|t| self.corners(t)).collect()
    }

    pub fn translated(mut self, by: Vec3) -> Mesh {
        self.vertices.iter_mut().for_each(|v| *v += by);
        self
    }

    /// The closest point of triangle `t` to `p`, if the contact there counts (see module doc).
    pub fn contact_point(&self, t: usize, p: &Vec3) -> Option<Vec3> {
        self.contact_within(t, p, f64::INFINITY).1
    }

    /// The closest point of triangle t to `p`, and [`Mesh::contact_point`] when a sphere of
    /// `radius` centred at `p` reaches that point (`None` otherwise, without the edge and
    /// corner rules, which look at the neighbouring triangles).
    pub fn contact_within(&self, t: usize, p: &Vec3, radius: f64) -> (Vec3, Option<Vec3>) {
        let (c, feature) = closest_on_triangle(p, &self.corners(t));
        if (p - c).norm_squared() >= radius * radius {
            return (c, None);
        }
        let contact = match feature {
            Feature::Face => Some(c),
            Feature::Edge(k) => {
                let others = &self.edge_sharing[t][k as usize];
                let owner = others.iter().all(|&u| u > t as u32);
                let shared_edge = [
                    self.triangles[t][k as usize],
                    self.triangles[t][(k as usize + 1) % 3],
                ];
                let closest_everywhere = others.iter().all(|&u| {
                    let (_, f) = closest_on_triangle(p, &self.corners(u as usize));
                    self.feature_on_edge(u as usize, f, shared_edge)
                });
                (owner && closest_everywhere).then_some(c)
            }
            Feature::Corner(k) => {
                let v = self.triangles[t][k as usize];
                let sharing = &self.vertex_triangles[v as usize];
                let owner = sharing.first() == Some(&(t as u32));
                let closest_everywhere = sharing.iter().all(|&u| {
                    let (_, f) = closest_on_triangle(p, &self.corners(u as usize));
                    matches!(f, Feature::Corner(j) if self.triangles[u as usize][j as usize] == v)
                });
                (owner && closest_everywhere).then_some(c)
            }
        };
        (c, contact)
    }

    /// Whether feature `f` of triangle `u` lies on the edge with these two vertices (the edge
    /// itself or one of its end corners: all of them give the same closest point).
    fn feature_on_edge(&self, u: usize, f: Feature, edge: [u32; 2]) -> bool {
        let tri = self.triangles[u];
        match f {
            Feature::Face => false,
            Feature::Edge(j) => {
                let e = [tri[j as usize], tri[(j as usize + 1) % 3]];
                (e[0] == edge[0] && e[1] == edge[1]) || (e[0] == edge[1] && e[1] == edge[0])
            }
            Feature::Corner(j) => edge.contains(&tri[j as usize]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Mesh {
        let v = vec![
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        Mesh::new(v, vec![[0, 1, 2], [0, 2, 3]])
    }

    /// A roof: two faces meeting at a convex ridge along x at z = 1.
    fn roof() -> Mesh {
        let v = vec![
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
        ];
        Mesh::new(v, vec![[0, 1, 2], [0, 2, 3], [3, 2, 5], [3, 5, 4]])
    }

    fn contacts(m: &Mesh, p: Vec3) -> usize {
        (0..m.triangles.len())
            .filter(|&t| m.contact_point(t, &p).is_some())
            .count()
    }

    #[test]
    fn flat_shared_edge_counts_once() {
        let m = square();
        // Exactly above the diagonal, near it, and in the middle of one face.
        for p in [
            Vec3::new(0.5, 0.5, 0.1),
            Vec3::new(0.5, 0.5001, 0.1),
            Vec3::new(0.7, 0.2, 0.1),
        ] {
            assert_eq!(contacts(&m, p), 1, "{p:?}");
        }
    }

    #[test]
    fn convex_ridge_counts_once_and_its_corner_too() {
        let m = roof();
        assert_eq!(contacts(&m, Vec3::new(0.5, 0.0, 1.5)), 1);
        assert_eq!(contacts(&m, Vec3::new(0.5, 0.05, 1.5)), 1);
        assert_eq!(contacts(&m, Vec3::new(0.5, -0.3, 1.2)), 1);
        assert_eq!(contacts(&m, Vec3::new(-0.5, 0.0, 1.5)), 1);
        let (c, f) = closest_on_triangle(&Vec3::new(0.5, 0.0, 1.5), &m.corners(1));
        assert_eq!(f, Feature::Edge(1));
        assert!((c - Vec3::new(0.5, 0.0, 1.0)).norm() < 1e-15);
    }

    #[test]
    fn concave_valley_touches_both_faces() {
        let mut m = roof();
        m.vertices.iter_mut().for_each(|v| v.z = -v.z);
        let m = Mesh::new(m.vertices.clone(), m.triangles.clone());
        assert_eq!(contacts(&m, Vec3::new(0.5, 0.0, -0.9)), 2);
    }
}
