//! What a checked scene builds: materials, particle types, the contact table, the time step,
//! the charge, the liquid state and the engine.

use super::Scene;
use crate::apparatus::Build;
use crate::contact::contact_time;
use crate::engine::{Engine, EngineError, EngineSettings, Particles};
use crate::material::{ContactSettings, ContactTable, Interaction, Material, ParticleType};
use crate::start::{self, StartError};
use crate::wall::{Motion, Walls};
use crate::wet::Wet;
use crate::Vec3;
use std::collections::BTreeMap;
use std::path::PathBuf;
use wetdem_core::bridge::film::liquid_for_thickness;
use wetdem_core::bridge::film::uniform_film;
use wetdem_core::bridge::tables::{families, YoungLaplace};
use wetdem_core::liquid::WallSize;

impl Scene {
    /// Materials, with the index of each name.
    fn materials(&self) -> (Vec<Material>, BTreeMap<&str, usize>) {
        let index: BTreeMap<&str, usize> = self
            .file
            .materials
            .keys()
            .enumerate()
            .map(|(i, k)| (k.as_str(), i))
            .collect();
        let list = self
            .file
            .materials
            .iter()
            .map(|(k, m)| Material {
                name: k.clone(),
                contact_angle: m.contact_angle_deg.to_radians(),
            })
            .collect();
        (list, index)
    }

    /// Particle types (one per class), in class order.
    pub fn particle_types(&self) -> Vec<ParticleType> {
        let (_, index) = self.materials();
        self.file
            .particles
            .class
            .iter()
            .map(|c| {
                let material = c
                    .material
                    .as_deref()
                    .unwrap_or(&self.file.particles.material);
                let r = 0.5 * c.diameter;
                let mass = c.mass.unwrap_or_else(|| {
                    self.file.materials[material].density.expect("checked") * 4.0 / 3.0
                        * std::f64::consts::PI
                        * r
                        * r
                        * r
                });
                ParticleType {
                    name: c.name.clone(),
                    material: index[material],
                    radius: r,
                    mass,
                }
            })
            .collect()
    }

    pub fn material_list(&self) -> Vec<Material> {
        self.materials().0
    }

    pub fn contact_table(&self) -> ContactTable {
        let (materials, _) = self.materials();
        let c = &self.file.contact;
        let settings = ContactSettings {
            kn: c.kn,
            kt: c.kn * c.kt_over_kn,
            tangential_damping: c.tangential_damping,
            rolling: c.rolling,
        };
        ContactTable::build(
            &self.particle_types(),
            materials.len(),
            &[self.wall_material()],
            &settings,
            |a, b| {
                let it = self
                    .interaction(&materials[a].name, &materials[b].name)
                    .expect("checked: every used pair has one");
                Interaction {
                    friction: it.friction,
                    rolling_arm: it.rolling_arm,
                    restitution: it.restitution,
                }
            },
        )
    }

    pub fn wall_material(&self) -> usize {
        self.materials().1[self.file.apparatus.wall_material.as_str()]
    }

    /// The time step: given, or the shortest contact time of any pair in the scene (particle
    /// pairs and particle-wall) over `steps_per_contact`.
    pub fn time_step(&self) -> f64 {
        if let Some(dt) = self.file.run.dt {
            return dt;
        }
        let types = self.particle_types();
        let table = self.contact_table();
        let wall = self.wall_material();
        let mut shortest = f64::INFINITY;
        for (i, a) in types.iter().enumerate() {
            let pw = table.wall(i, wall);
            shortest = shortest.min(contact_time(pw.kn, pw.gamma_n, a.mass));
            for (j, b) in types.iter().enumerate() {
                let pp = table.pair(i, j);
                shortest = shortest.min(contact_time(
                    pp.kn,
                    pp.gamma_n,
                    a.mass * b.mass / (a.mass + b.mass),
                ));
            }
        }
        shortest / self.file.run.steps_per_contact
    }

    pub fn motion(&self) -> Motion {
        let m = &self.file.motion;
        Motion {
            frequency: m.frequency,
            amplitude: m.amplitude,
            phase: m.phase_deg.map(f64::to_radians),
            start: m.start,
        }
    }

    /// Counts per class after scaling (at least one particle per class).
    pub fn counts(&self) -> Vec<usize> {
        let s = self.file.particles.scale;
        self.file
            .particles
            .class
            .iter()
            .map(|c| ((c.count as f64 * s).round() as usize).max(1))
            .collect()
    }

    /// The path of the scene's start file, resolved against the scene's directory.
    pub fn start_path(&self) -> Option<PathBuf> {
        self.file.particles.start.as_ref().map(|p| self.dir.join(p))
    }

    /// The particles at t = 0: the scene's start file, or [`Scene::insert_particles`].
    pub fn start_particles(&self) -> Result<Particles, StartError> {
        match self.start_path() {
            Some(path) => start::read(&path, &self.particle_types()),
            None => Ok(self.insert_particles()),
        }
    }

    /// Particles at rest on a jittered lattice inside the feed bin, classes shuffled.
    pub fn insert_particles(&self) -> Particles {
        let types = self.particle_types();
        let counts = self.counts();
        let mut rng = SplitMix(self.file.run.seed ^ 0x9e37_79b9_7f4a_7c15);
        let mut kinds: Vec<u16> = counts
            .iter()
            .enumerate()
            .flat_map(|(k, &n)| std::iter::repeat_n(k as u16, n))
            .collect();
        for i in (1..kinds.len()).rev() {
            let j = (rng.next() % (i as u64 + 1)) as usize;
            kinds.swap(i, j);
        }
        let app = &self.file.apparatus.geometry;
        let r_max = types.iter().map(|t| t.radius).fold(0.0, f64::max);
        let spacing = 2.0 * r_max * 1.1;
        let usable = 0.5 * app.feed_bin_diameter - r_max * 1.05;
        let n_side = (usable / spacing).floor() as i64;
        let mut sites = Vec::new();
        for i in -n_side..=n_side {
            for j in -n_side..=n_side {
                let (x, y) = (i as f64 * spacing, j as f64 * spacing);
                if (x * x + y * y).sqrt() <= usable {
                    sites.push((x, y));
                }
            }
        }
        let mut particles = Particles::default();
        let z0 = app.feed_plate_z() + r_max * 1.05;
        for (n, &kind) in kinds.iter().enumerate() {
            let (x, y) = sites[n % sites.len()];
            let layer = (n / sites.len()) as f64;
            let jitter = 0.04 * spacing;
            let p = Vec3::new(
                x + jitter * rng.signed(),
                y + jitter * rng.signed(),
                z0 + layer * spacing,
            );
            let t = &types[kind as usize];
            particles.push(n as u32 + 1, kind, t.radius, t.mass, p, Vec3::zeros());
        }
        particles
    }

    /// The liquid state at t = 0: one film thickness on every particle holding M percent of
    /// the particles' mass in total, dry walls, transfer tables built as bridges rupture.
    pub fn wet_state(&self, particles: &Particles, walls: &Walls) -> Result<Wet, EngineError> {
        let l = self
            .file
            .liquid
            .as_ref()
            .expect("checked: a moist scene has [liquid]");
        let mut laws = l.laws();
        let total_mass: f64 = particles.mass.iter().sum();
        let volume = l.moisture_volume(self.moisture_percent(), total_mass);
        let h = uniform_film(&particles.radius, volume);
        let particle_liquid: Vec<f64> = particles
            .radius
            .iter()
            .map(|&r| liquid_for_thickness(r, h))
            .collect();
        let materials = self.material_list();
        let types = self.particle_types();
        let theta_type: Vec<f64> = types
            .iter()
            .map(|t| materials[t.material].contact_angle)
            .collect();
        let wall_sites: Vec<(f64, WallSize)> = walls
            .walls
            .iter()
            .map(|w| (materials[w.material].contact_angle, w.size))
            .collect();
        if laws.needs_tables() {
            let kinds: Vec<(f64, f64)> = types
                .iter()
                .zip(&theta_type)
                .map(|(t, &th)| (t.radius, th))
                .collect();
            let wall_angles: Vec<f64> = wall_sites.iter().map(|&(theta, _)| theta).collect();
            laws.tables = YoungLaplace::build(&families(&kinds, &wall_angles));
        }
        let transfer = l
            .transfer_tables()
            .map_err(|e| EngineError::Transfer(format!("transfer table: {e}")))?;
        Ok(Wet::new(
            laws,
            walls,
            particle_liquid,
            theta_type,
            wall_sites,
            transfer,
            l.density,
        ))
    }

    /// The engine for this scene (walls, particles, contact laws, and liquid when moist).
    pub fn engine(&self, threads: usize) -> Result<Engine, EngineError> {
        let geometry = &self.file.apparatus.geometry;
        let build = Build {
            natural: self.file.apparatus.natural_geometry,
            wall_material: self.wall_material(),
            motion: self.motion(),
            release_at: self.file.run.release,
        };
        let settings = EngineSettings {
            dt: self.time_step(),
            gravity: Vec3::from(self.file.run.gravity),
            skin: self.file.run.skin,
            reach: 0.0,
            collect_below: Some(geometry.bin_top()),
            threads,
        };
        let particles = self.start_particles()?;
        let walls = geometry.walls(&build);
        let wet = if self.is_moist() {
            Some(self.wet_state(&particles, &walls)?)
        } else {
            None
        };
        Engine::new(
            particles,
            self.particle_types(),
            self.contact_table(),
            walls,
            settings,
            wet,
        )
    }
}

/// A small deterministic generator (SplitMix64) for insertion jitter and shuffling.
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    /// Uniform in [-1, 1).
    fn signed(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}
