//! Walls: triangle meshes and exact shapes (wires as cylinders, the sieve frame and bins as
//! tubes, plates as discs), their prescribed motion and removal.

use super::mesh::Mesh;
use super::Vec3;
use std::f64::consts::PI;
use wetdem_core::spatial::BoxGrid;

/// Sinusoidal translation per axis, shared by every wall of a group:
/// d_k(t) = A_k [sin(2 pi f (t - start) + phi_k) - sin(phi_k)] for t >= start, so the motion starts
/// from the reference position (no jump into resting particles). An elliptical screen stroke is
/// a vertical and a horizontal component a quarter period apart.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    pub frequency: f64,
    pub amplitude: [f64; 3],
    /// Radians.
    pub phase: [f64; 3],
    pub start: f64,
}

impl Motion {
    pub fn displacement(&self, t: f64) -> Vec3 {
        let arg = 2.0 * PI * self.frequency * (t - self.start).max(0.0);
        Vec3::from_fn(|k, _| {
            self.amplitude[k] * ((arg + self.phase[k]).sin() - self.phase[k].sin())
        })
    }

    pub fn velocity(&self, t: f64) -> Vec3 {
        if t < self.start {
            return Vec3::zeros();
        }
        let w = 2.0 * PI * self.frequency;
        let arg = w * (t - self.start);
        Vec3::from_fn(|k, _| self.amplitude[k] * w * (arg + self.phase[k]).cos())
    }

    /// Largest distance from the reference position.
    pub fn reach(&self) -> f64 {
        2.0 * self.amplitude.iter().map(|a| a * a).sum::<f64>().sqrt()
    }
}

/// The geometric form of one wall element.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Triangle `triangle` of mesh `mesh` (contact rule in [`super::mesh`]).
    Triangle { mesh: u32, triangle: u32 },
    /// The outside of a finite cylinder from `a` to `b` with hemispherical ends: a screen wire.
    Wire { a: Vec3, b: Vec3, radius: f64 },
    /// The lateral surface of a vertical cylinder (both sides): the sieve frame, bins.
    Tube {
        axis: Vec3,
        radius: f64,
        z0: f64,
        z1: f64,
    },
    /// A horizontal disc (both sides): the feed bin's bottom plate, the bin floor.
    Disc { centre: Vec3, radius: f64 },
}

/// Whether a wall is a large wall or a wire thinner than the particles: what its bridges'
/// laws need of it.
pub use wetdem_core::liquid::WallSize;

#[derive(Clone, Debug)]
pub struct Wall {
    pub name: String,
    /// Index into the wall materials.
    pub material: usize,
    /// Index into [`Walls::groups`].
    pub group: usize,
    /// Time at which the wall disappears (the feed bin's plate being pulled out).
    pub removed_at: Option<f64>,
    pub size: WallSize,
    pub area: f64,
}

impl Wall {
    pub fn active(&self, t: f64) -> bool {
        self.removed_at.is_none_or(|r| t < r)
    }
}

#[derive(Clone, Debug)]
pub struct Element {
    pub shape: Shape,
    pub wall: u32,
}

/// Walls that move together.
#[derive(Clone, Debug, Default)]
pub struct Group {
    pub motion: Option<Motion>,
    /// This group's elements by their bounds in its frame.
    index: BoxGrid,
}

impl Group {
    pub fn displacement(&self, t: f64) -> Vec3 {
        self.motion.map_or(Vec3::zeros(), |m| m.displacement(t))
    }
    pub fn velocity(&self, t: f64) -> Vec3 {
        self.motion.map_or(Vec3::zeros(), |m| m.velocity(t))
    }
}

/// All walls of a scene.
#[derive(Clone, Debug, Default)]
pub struct Walls {
    pub walls: Vec<Wall>,
    pub meshes: Vec<Mesh>,
    pub elements: Vec<Element>,
    pub groups: Vec<Group>,
}

/// [m]: about a particle diameter.
const GRID_CELL: f64 = 0.01;

impl Walls {
    /// Adds a motion group and returns its index.
    pub fn add_group(&mut self, motion: Option<Motion>) -> usize {
        self.groups.push(Group {
            motion,
            ..Group::default()
        });
        self.groups.len() - 1
    }

    /// Adds a wall made of the given shapes (or of `mesh`'s triangles) and returns its index.
    pub fn add_wall(&mut self, mut wall: Wall, shapes: Vec<Shape>, mesh: Option<Mesh>) -> usize {
        let id = self.walls.len() as u32;
        let mut shapes = shapes;
        if let Some(mesh) = mesh {
            let m = self.meshes.len() as u32;
            shapes.extend((0..mesh.triangles.len() as u32).map(|t| Shape::Triangle {
                mesh: m,
                triangle: t,
            }));
            self.meshes.push(mesh);
        }
        wall.area = shapes.iter().map(|s| self.area(s)).sum();
        self.walls.push(wall);
        for shape in shapes {
            self.elements.push(Element { shape, wall: id });
        }
        id as usize
    }

    fn area(&self, s: &Shape) -> f64 {
        match s {
            Shape::Triangle { mesh, triangle } => {
                self.meshes[*mesh as usize].area(*triangle as usize)
            }
            Shape::Wire { a, b, radius } => {
                2.0 * PI * radius * (b - a).norm() + 4.0 * PI * radius * radius
            }
            Shape::Tube { radius, z0, z1, .. } => 2.0 * PI * radius * (z1 - z0),
            Shape::Disc { radius, .. } => PI * radius * radius,
        }
    }

    /// Buckets the elements for candidate search; call once all walls are added.
    pub fn index(&mut self) {
        let mut items = vec![Vec::new(); self.groups.len()];
        for (e, el) in self.elements.iter().enumerate() {
            items[self.walls[el.wall as usize].group].push((e as u32, self.bounds(&el.shape)));
        }
        for (group, items) in self.groups.iter_mut().zip(items) {
            group.index = BoxGrid::new(GRID_CELL, items);
        }
    }

    /// Axis-aligned bounds of an element in its group's reference frame.
    pub fn bounds(&self, s: &Shape) -> (Vec3, Vec3) {
        match s {
            Shape::Triangle { mesh, triangle } => {
                let c = self.meshes[*mesh as usize].corners(*triangle as usize);
                (c[0].inf(&c[1]).inf(&c[2]), c[0].sup(&c[1]).sup(&c[2]))
            }
            Shape::Wire { a, b, radius } => {
                let r = Vec3::repeat(*radius);
                (a.inf(b) - r, a.sup(b) + r)
            }
            Shape::Tube {
                axis,
                radius,
                z0,
                z1,
            } => (
                Vec3::new(axis.x - radius, axis.y - radius, *z0),
                Vec3::new(axis.x + radius, axis.y + radius, *z1),
            ),
            Shape::Disc { centre, radius } => {
                let r = Vec3::new(*radius, *radius, 0.0);
                (centre - r, centre + r)
            }
        }
    }

    /// Overall bounds of all walls (reference positions).
    pub fn extent(&self) -> Option<(Vec3, Vec3)> {
        self.elements
            .iter()
            .map(|e| self.bounds(&e.shape))
            .reduce(|(a, b), (c, d)| (a.inf(&c), b.sup(&d)))
    }

    /// The walls at time `t`, for many queries: each group's displacement is computed once.
    pub fn at(&self, t: f64) -> WallsAt<'_> {
        WallsAt {
            walls: self,
            time: t,
            displacements: self.groups.iter().map(|g| g.displacement(t)).collect(),
        }
    }
}

/// [`Walls`] at one time.
pub struct WallsAt<'a> {
    walls: &'a Walls,
    time: f64,
    displacements: Vec<Vec3>,
}

impl WallsAt<'_> {
    /// Each wall group's displacement, in group order.
    pub fn displacements(&self) -> &[Vec3] {
        &self.displacements
    }

    /// Elements of active walls that come within `reach` of `p` (a world position), ascending.
    pub fn candidates(&self, p: &Vec3, reach: f64, out: &mut Vec<u32>) {
        let (w, t) = (self.walls, self.time);
        out.clear();
        for (g, shift) in w.groups.iter().zip(&self.displacements) {
            let q = p - shift;
            let before = out.len();
            g.index.near(&q, reach, out);
            let mut kept = before;
            for i in before..out.len() {
                let e = out[i] as usize;
                if w.walls[w.elements[e].wall as usize].active(t)
                    && (q - w.closest_point(e, &q)).norm() <= reach
                {
                    out[kept] = e as u32;
                    kept += 1;
                }
            }
            out.truncate(kept);
        }
        out.sort_unstable();
        out.dedup();
    }
}

impl Walls {
    /// The closest point of element `e` to `q` (both in the group's reference frame), whatever
    /// the contact rule says.
    pub fn closest_point(&self, e: usize, q: &Vec3) -> Vec3 {
        self.closest_and_contact(e, q, 0.0).0
    }

    /// [`Walls::closest_point`] and, when a sphere of `radius` centred at `q` may touch,
    /// [`Walls::contact_point`], sharing their work: a triangle's edge and corner rules are
    /// asked only within `radius`, and every other shape has its closest point at its contact.
    #[inline]
    pub fn closest_and_contact(&self, e: usize, q: &Vec3, radius: f64) -> (Vec3, Option<Vec3>) {
        match &self.elements[e].shape {
            Shape::Triangle { mesh, triangle } => {
                self.meshes[*mesh as usize].contact_within(*triangle as usize, q, radius)
            }
            _ => {
                let contact = self.contact_point(e, q);
                (contact.unwrap_or(*q), contact)
            }
        }
    }

    /// Where a sphere centred at `q` (group frame) touches element `e`, if that contact counts.
    #[inline]
    pub fn contact_point(&self, e: usize, q: &Vec3) -> Option<Vec3> {
        match &self.elements[e].shape {
            Shape::Triangle { mesh, triangle } => {
                self.meshes[*mesh as usize].contact_point(*triangle as usize, q)
            }
            Shape::Wire { a, b, radius } => {
                let ab = b - a;
                let s = ((q - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0);
                let on_axis = a + ab * s;
                let d = q - on_axis;
                let n = d.norm();
                (n > 0.0).then(|| on_axis + d * (radius / n))
            }
            Shape::Tube {
                axis,
                radius,
                z0,
                z1,
            } => {
                let h = Vec3::new(q.x - axis.x, q.y - axis.y, 0.0);
                let rho = h.norm();
                (rho > 0.0).then(|| {
                    let rim = h * (radius / rho);
                    Vec3::new(axis.x + rim.x, axis.y + rim.y, q.z.clamp(*z0, *z1))
                })
            }
            Shape::Disc { centre, radius } => {
                let mut h = Vec3::new(q.x - centre.x, q.y - centre.y, 0.0);
                let rho = h.norm();
                if rho > *radius {
                    h *= radius / rho;
                }
                Some(Vec3::new(centre.x + h.x, centre.y + h.y, centre.z))
            }
        }
    }

    /// Group of element `e`.
    #[inline]
    pub fn group_of(&self, e: usize) -> &Group {
        &self.groups[self.walls[self.elements[e].wall as usize].group]
    }

    /// Triangle soup of a wall, natural shapes tessellated (wires as `wire_sides`-gon prisms,
    /// tubes and discs with `round_sides` facets), at the wall's reference position.
    pub fn tessellate(&self, wall: usize, wire_sides: usize, round_sides: usize) -> Vec<[Vec3; 3]> {
        let mut out = Vec::new();
        for el in self.elements.iter().filter(|e| e.wall as usize == wall) {
            match &el.shape {
                Shape::Triangle { mesh, triangle } => {
                    out.push(self.meshes[*mesh as usize].corners(*triangle as usize))
                }
                Shape::Wire { a, b, radius } => prism(&mut out, a, b, *radius, wire_sides),
                Shape::Tube {
                    axis,
                    radius,
                    z0,
                    z1,
                } => {
                    for k in 0..round_sides {
                        let p = |k: usize, z: f64| {
                            let phi = 2.0 * PI * (k % round_sides) as f64 / round_sides as f64;
                            Vec3::new(axis.x + radius * phi.cos(), axis.y + radius * phi.sin(), z)
                        };
                        let (a, b, c, d) = (p(k, *z0), p(k + 1, *z0), p(k + 1, *z1), p(k, *z1));
                        out.push([a, b, c]);
                        out.push([a, c, d]);
                    }
                }
                Shape::Disc { centre, radius } => {
                    for k in 0..round_sides {
                        let p = |k: usize| {
                            let phi = 2.0 * PI * (k % round_sides) as f64 / round_sides as f64;
                            centre + Vec3::new(radius * phi.cos(), radius * phi.sin(), 0.0)
                        };
                        out.push([*centre, p(k), p(k + 1)]);
                    }
                }
            }
        }
        out
    }
}

/// A closed prism around the segment a-b (the triangle form of a wire, as LIGGGHTS meshes it).
fn prism(out: &mut Vec<[Vec3; 3]>, a: &Vec3, b: &Vec3, radius: f64, sides: usize) {
    let axis = (b - a).normalize();
    let helper = if axis.z.abs() < 0.9 {
        Vec3::z()
    } else {
        Vec3::x()
    };
    let u = axis.cross(&helper).normalize();
    let v = axis.cross(&u);
    let ring = |centre: &Vec3, k: usize| {
        let phi = 2.0 * PI * (k % sides) as f64 / sides as f64;
        centre + (u * phi.cos() + v * phi.sin()) * radius
    };
    for k in 0..sides {
        let (p0, p1, q0, q1) = (ring(a, k), ring(a, k + 1), ring(b, k), ring(b, k + 1));
        out.push([p0, q0, q1]);
        out.push([p0, q1, p1]);
        out.push([*a, p1, p0]);
        out.push([*b, q0, q1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn motion_starts_at_rest_position_and_velocity_is_its_derivative() {
        let m = Motion {
            frequency: 50.6,
            amplitude: [1e-4, 0.0, 9e-4],
            phase: [PI / 2.0, 0.0, 0.0],
            start: 0.1,
        };
        assert_eq!(m.displacement(0.05), Vec3::zeros());
        assert!(m.displacement(0.1).norm() < 1e-18);
        let (t, h) = (0.1234, 1e-7);
        let fd = (m.displacement(t + h) - m.displacement(t - h)) / (2.0 * h);
        assert!((fd - m.velocity(t)).norm() < 1e-6 * m.velocity(t).norm());
    }

    #[test]
    fn natural_shapes_give_exact_contact_points() {
        let mut w = Walls::default();
        let g = w.add_group(None);
        let wall = Wall {
            name: "w".into(),
            material: 0,
            group: g,
            removed_at: Some(1.0),
            size: WallSize::Large,
            area: 0.0,
        };
        w.add_wall(
            wall,
            vec![
                Shape::Wire {
                    a: Vec3::new(-1.0, 0.0, 0.0),
                    b: Vec3::new(1.0, 0.0, 0.0),
                    radius: 0.001,
                },
                Shape::Tube {
                    axis: Vec3::zeros(),
                    radius: 0.1,
                    z0: 0.0,
                    z1: 0.05,
                },
            ],
            None,
        );
        w.index();
        let q = Vec3::new(0.3, 0.003, 0.004);
        let c = w.contact_point(0, &q).unwrap();
        assert!(((q - c).norm() - 0.004).abs() < 1e-15);
        let c = w.contact_point(1, &Vec3::new(0.06, 0.08, 0.02)).unwrap();
        assert!((c - Vec3::new(0.06, 0.08, 0.02) / 0.1 * 0.1).norm() < 1e-15);
        let mut out = Vec::new();
        w.at(0.0).candidates(&q, 0.005, &mut out);
        assert_eq!(out, vec![0]);
        w.at(2.0).candidates(&q, 0.005, &mut out);
        assert!(out.is_empty(), "removed walls are no candidates");
    }
}
