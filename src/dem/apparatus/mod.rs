//! The batch screening apparatus (the paper's section 5.1) as geometry: feed bin with a
//! removable bottom plate, circular sieve (frame and two orthogonal layers of cylindrical wires
//! clipped to it), outlet (funnel and inclined impact plate) and the stationary collecting bin.
//! Everything but the collecting bin vibrates together.
//!
//! Coordinates: z up, the top of the upper wire layer at z = 0, the sieve axis at x = y = 0.
//! The native engine uses the exact shapes (wires as cylinders, frame and bins as tubes,
//! plates as discs) or, for a cross-check, their triangle form; the same triangles are written
//! as STL for LIGGGHTS.

use crate::mesh::Mesh;
use crate::wall::{Motion, Shape, Wall, WallSize, Walls};
use crate::Vec3;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Dimensions \[m\] and layout of the apparatus.
#[derive(Clone, Debug, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct Apparatus {
    /// Inner diameter of the sieve frame (200 mm test sieve).
    pub sieve_diameter: f64,
    /// Height of the frame above the screen.
    pub frame_height: f64,
    /// Clear opening between neighbouring wires.
    pub aperture: f64,
    pub wire_diameter: f64,
    pub feed_bin_diameter: f64,
    pub feed_bin_height: f64,
    /// Height of the feed bin's bottom plate above the frame's top.
    pub feed_bin_gap: f64,
    /// Vertical extent of the funnel below the screen.
    pub funnel_depth: f64,
    pub outlet_diameter: f64,
    /// Inclination of the impact plate below the outlet \[deg\].
    pub impact_plate_angle_deg: f64,
    /// Side of the square impact plate.
    pub impact_plate_size: f64,
    /// Drop from the outlet to the impact plate's centre.
    pub impact_plate_drop: f64,
    pub bin_diameter: f64,
    pub bin_depth: f64,
    /// Facets around the frame, bins and funnel in the triangle form.
    pub round_facets: usize,
    /// Sides of a wire's prism in the triangle form.
    pub wire_facets: usize,
}

impl Default for Apparatus {
    fn default() -> Self {
        Apparatus {
            sieve_diameter: 0.2,
            frame_height: 0.05,
            aperture: 0.008,
            wire_diameter: 0.002,
            feed_bin_diameter: 0.17,
            feed_bin_height: 0.12,
            feed_bin_gap: 0.01,
            funnel_depth: 0.1,
            outlet_diameter: 0.06,
            impact_plate_angle_deg: 30.0,
            impact_plate_size: 0.12,
            impact_plate_drop: 0.04,
            bin_diameter: 0.4,
            bin_depth: 0.15,
            round_facets: 96,
            wire_facets: 8,
        }
    }
}

/// The walls of the apparatus, by role.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    FeedBin,
    FeedPlate,
    Frame,
    Screen,
    Funnel,
    ImpactPlate,
    CollectingBin,
}

impl Part {
    pub const ALL: [Part; 7] = [
        Part::FeedBin,
        Part::FeedPlate,
        Part::Frame,
        Part::Screen,
        Part::Funnel,
        Part::ImpactPlate,
        Part::CollectingBin,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Part::FeedBin => "feed_bin",
            Part::FeedPlate => "feed_plate",
            Part::Frame => "frame",
            Part::Screen => "screen",
            Part::Funnel => "funnel",
            Part::ImpactPlate => "impact_plate",
            Part::CollectingBin => "collecting_bin",
        }
    }
}

/// How the engine should see the apparatus.
#[derive(Clone, Copy, Debug)]
pub struct Build {
    /// Exact cylinders, tubes and discs (true) or their triangle form (false).
    pub natural: bool,
    pub wall_material: usize,
    pub motion: Motion,
    /// When the feed bin's plate is pulled out \[s\].
    pub release_at: f64,
}

impl Apparatus {
    pub fn check(&self) -> Result<(), String> {
        let positive = [
            ("sieve_diameter", self.sieve_diameter),
            ("frame_height", self.frame_height),
            ("aperture", self.aperture),
            ("wire_diameter", self.wire_diameter),
            ("feed_bin_diameter", self.feed_bin_diameter),
            ("feed_bin_height", self.feed_bin_height),
            ("funnel_depth", self.funnel_depth),
            ("outlet_diameter", self.outlet_diameter),
            ("impact_plate_size", self.impact_plate_size),
            ("bin_diameter", self.bin_diameter),
            ("bin_depth", self.bin_depth),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(format!(
                    "{name} must be a positive length in metres, got {v}"
                ));
            }
        }
        if self.feed_bin_diameter > self.sieve_diameter {
            return Err("feed_bin_diameter must not exceed sieve_diameter".into());
        }
        if self.outlet_diameter >= self.sieve_diameter {
            return Err("outlet_diameter must be smaller than sieve_diameter".into());
        }
        // Two openings across at least, or the "screen" is a few wires or a solid plate.
        let pitch = self.aperture + self.wire_diameter;
        if 2.0 * pitch > self.sieve_diameter {
            return Err(format!(
                "wire_diameter plus aperture ({pitch} m) must be at most half of sieve_diameter ({} m): the screen needs two openings across",
                self.sieve_diameter
            ));
        }
        if self.round_facets < 8 || self.wire_facets < 3 {
            return Err("round_facets must be at least 8 and wire_facets at least 3".into());
        }
        Ok(())
    }

    fn radius(&self) -> f64 {
        0.5 * self.sieve_diameter
    }

    /// Bottom of the lower wire layer.
    pub fn screen_bottom(&self) -> f64 {
        -2.0 * self.wire_diameter
    }

    /// Height of the feed bin's bottom plate.
    pub fn feed_plate_z(&self) -> f64 {
        self.frame_height + self.feed_bin_gap
    }

    fn outlet_z(&self) -> f64 {
        self.screen_bottom() - self.funnel_depth
    }

    fn impact_centre(&self) -> Vec3 {
        Vec3::new(0.0, 0.0, self.outlet_z() - self.impact_plate_drop)
    }

    /// Height of the collecting bin's rim: particles below it have passed the screen.
    pub fn bin_top(&self) -> f64 {
        let half = 0.5 * self.impact_plate_size;
        self.impact_centre().z - half * self.impact_plate_angle_deg.to_radians().sin() - 0.01
    }

    /// Wire axes: upper layer along x, lower layer along y, each clipped to the frame.
    pub fn wires(&self) -> Vec<(Vec3, Vec3)> {
        let (r, w) = (self.radius(), self.wire_diameter);
        let pitch = self.aperture + w;
        let mut out = Vec::new();
        for (layer, z) in [(0, -0.5 * w), (1, -1.5 * w)] {
            let n = (r / pitch).ceil() as i64;
            for k in -n..n {
                let offset = (k as f64 + 0.5) * pitch;
                if offset.abs() >= r - 0.5 * w {
                    continue;
                }
                let half = (r * r - offset * offset).sqrt();
                let (a, b) = if layer == 0 {
                    (Vec3::new(-half, offset, z), Vec3::new(half, offset, z))
                } else {
                    (Vec3::new(offset, -half, z), Vec3::new(offset, half, z))
                };
                out.push((a, b));
            }
        }
        out
    }

    fn shapes(&self, part: Part) -> Vec<Shape> {
        let axis = Vec3::zeros();
        let fr = 0.5 * self.feed_bin_diameter;
        match part {
            Part::FeedBin => vec![Shape::Tube {
                axis,
                radius: fr,
                z0: self.feed_plate_z(),
                z1: self.feed_plate_z() + self.feed_bin_height,
            }],
            Part::FeedPlate => vec![Shape::Disc {
                centre: Vec3::new(0.0, 0.0, self.feed_plate_z()),
                radius: fr,
            }],
            Part::Frame => {
                vec![Shape::Tube {
                    axis,
                    radius: self.radius(),
                    z0: self.screen_bottom(),
                    z1: self.frame_height,
                }]
            }
            Part::Screen => self
                .wires()
                .into_iter()
                .map(|(a, b)| Shape::Wire {
                    a,
                    b,
                    radius: 0.5 * self.wire_diameter,
                })
                .collect(),
            Part::CollectingBin => {
                let floor = self.bin_top() - self.bin_depth;
                vec![
                    Shape::Tube {
                        axis,
                        radius: 0.5 * self.bin_diameter,
                        z0: floor,
                        z1: self.bin_top(),
                    },
                    Shape::Disc {
                        centre: Vec3::new(0.0, 0.0, floor),
                        radius: 0.5 * self.bin_diameter,
                    },
                ]
            }
            Part::Funnel | Part::ImpactPlate => Vec::new(),
        }
    }

    fn mesh(&self, part: Part) -> Option<Mesh> {
        match part {
            Part::Funnel => {
                let n = self.round_facets;
                let (z0, z1) = (self.screen_bottom(), self.outlet_z());
                let (r0, r1) = (self.radius(), 0.5 * self.outlet_diameter);
                let ring = |k: usize, r: f64, z: f64| {
                    let phi = 2.0 * PI * (k % n) as f64 / n as f64;
                    Vec3::new(r * phi.cos(), r * phi.sin(), z)
                };
                let mut soup = Vec::with_capacity(2 * n);
                for k in 0..n {
                    let (a, b, c, d) = (
                        ring(k, r0, z0),
                        ring(k + 1, r0, z0),
                        ring(k + 1, r1, z1),
                        ring(k, r1, z1),
                    );
                    soup.push([a, b, c]);
                    soup.push([a, c, d]);
                }
                Some(Mesh::from_soup(&soup))
            }
            Part::ImpactPlate => {
                let h = 0.5 * self.impact_plate_size;
                let (s, c) = self.impact_plate_angle_deg.to_radians().sin_cos();
                let centre = self.impact_centre();
                let p = |u: f64, v: f64| centre + Vec3::new(u * c, v, -u * s);
                let (a, b, cc, d) = (p(-h, -h), p(h, -h), p(h, h), p(-h, h));
                Some(Mesh::from_soup(&[[a, b, cc], [a, cc, d]]))
            }
            _ => None,
        }
    }

    /// The walls for the engine. Group 0 vibrates with `build.motion`; group 1 (the collecting
    /// bin) stands still.
    pub fn walls(&self, build: &Build) -> Walls {
        let mut walls = Walls::default();
        let moving = walls.add_group(Some(build.motion));
        let still = walls.add_group(None);
        for part in Part::ALL {
            let wall = Wall {
                name: part.name().into(),
                material: build.wall_material,
                group: if part == Part::CollectingBin {
                    still
                } else {
                    moving
                },
                removed_at: (part == Part::FeedPlate).then_some(build.release_at),
                size: if part == Part::Screen {
                    WallSize::Wire {
                        radius: 0.5 * self.wire_diameter,
                    }
                } else {
                    WallSize::Large
                },
                area: 0.0,
            };
            let shapes = self.shapes(part);
            if build.natural || shapes.is_empty() {
                walls.add_wall(wall, shapes, self.mesh(part));
            } else {
                let soup = self.triangles_of(&shapes);
                walls.add_wall(wall, Vec::new(), Some(Mesh::from_soup(&soup)));
            }
        }
        walls
    }

    fn triangles_of(&self, shapes: &[Shape]) -> Vec<[Vec3; 3]> {
        let mut tmp = Walls::default();
        let g = tmp.add_group(None);
        let id = tmp.add_wall(
            Wall {
                name: String::new(),
                material: 0,
                group: g,
                removed_at: None,
                size: WallSize::Large,
                area: 0.0,
            },
            shapes.to_vec(),
            None,
        );
        tmp.tessellate(id, self.wire_facets, self.round_facets)
    }

    /// Triangle form of one part, as LIGGGHTS meshes it.
    pub fn triangles(&self, part: Part) -> Vec<[Vec3; 3]> {
        match self.mesh(part) {
            Some(m) => m.soup(),
            None => self.triangles_of(&self.shapes(part)),
        }
    }

    /// Writes one ASCII STL per part into `dir` (`feed_bin.stl`, ...), returning the paths.
    pub fn write_stl(&self, dir: &Path) -> std::io::Result<Vec<PathBuf>> {
        Part::ALL
            .iter()
            .map(|&part| {
                let path = dir.join(format!("{}.stl", part.name()));
                crate::stl::write_ascii(&path, part.name(), &self.triangles(part)).map(|()| path)
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wires_are_spaced_by_aperture_and_clipped_to_the_frame() {
        let a = Apparatus::default();
        let wires = a.wires();
        let upper: Vec<_> = wires
            .iter()
            .filter(|(p, _)| p.z > -a.wire_diameter)
            .collect();
        assert_eq!(upper.len() * 2, wires.len());
        let gap = upper[1].0.y - upper[0].0.y - a.wire_diameter;
        assert!((gap - a.aperture).abs() < 1e-15);
        for (p, q) in &wires {
            for end in [p, q] {
                assert!(((end.x * end.x + end.y * end.y).sqrt() - 0.1).abs() < 1e-12);
            }
        }
        // The two layers touch: upper wires rest on the lower ones.
        let lower = wires.iter().find(|(p, _)| p.z < -a.wire_diameter).unwrap();
        assert!(((upper[0].0.z - lower.0.z) - a.wire_diameter).abs() < 1e-15);
    }
}
