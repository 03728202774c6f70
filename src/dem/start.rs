//! The particles' start as a LIGGGHTS data file (`read_data`, `atom_style sphere`): written once,
//! read by both engines, so two runs of one scene start from the same positions and velocities
//! and a difference in their results measures the engines, not the charging.
//!
//! Layout: a title line, `N atoms`, `T atom types`, the box (`xlo xhi` ...), then `Atoms`
//! (`id type diameter density x y z`) and `Velocities` (`id vx vy vz wx wy wz`). Numbers are
//! written to full precision; LIGGGHTS computes each mass as density x volume, which this module
//! inverts, so the masses agree to the last bit or two.

use super::engine::Particles;
use super::material::ParticleType;
use super::Vec3;
use std::f64::consts::PI;
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use wetdem_core::output::write_atomic;

/// A data-file error with its place.
#[derive(Debug, Clone, PartialEq)]
pub struct StartError {
    pub file: PathBuf,
    pub line: Option<usize>,
    pub message: String,
}

impl fmt::Display for StartError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some(line) => write!(f, "{}:{line}: {}", self.file.display(), self.message),
            None => write!(f, "{}: {}", self.file.display(), self.message),
        }
    }
}

impl std::error::Error for StartError {}

fn sphere_volume(radius: f64) -> f64 {
    4.0 / 3.0 * PI * radius * radius * radius
}

/// The density LIGGGHTS is given for a sphere of this mass and radius (it computes the mass back
/// as density x volume).
pub fn density(mass: f64, radius: f64) -> f64 {
    mass / sphere_volume(radius)
}

/// Writes `particles` as a LIGGGHTS data file with `types` atom types (the particle classes and
/// any wall types after them) and the box `bounds`.
pub fn write(
    path: &Path,
    title: &str,
    particles: &Particles,
    types: usize,
    bounds: (Vec3, Vec3),
) -> std::io::Result<()> {
    let (lo, hi) = bounds;
    write_atomic(path, |w| {
        writeln!(w, "LIGGGHTS data file: {}", title.replace('\n', " "))?;
        writeln!(w)?;
        writeln!(w, "{} atoms", particles.len())?;
        writeln!(w, "{types} atom types")?;
        writeln!(w)?;
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            writeln!(w, "{:e} {:e} {axis}lo {axis}hi", lo[k], hi[k])?;
        }
        writeln!(w, "\nAtoms\n")?;
        for i in 0..particles.len() {
            let (r, x) = (particles.radius[i], particles.x[i]);
            writeln!(
                w,
                "{} {} {:e} {:e} {:e} {:e} {:e}",
                particles.id[i],
                particles.kind[i] + 1,
                2.0 * r,
                density(particles.mass[i], r),
                x.x,
                x.y,
                x.z
            )?;
        }
        writeln!(w, "\nVelocities\n")?;
        for i in 0..particles.len() {
            let (v, o) = (particles.v[i], particles.omega[i]);
            writeln!(
                w,
                "{} {:e} {:e} {:e} {:e} {:e} {:e}",
                particles.id[i], v.x, v.y, v.z, o.x, o.y, o.z
            )?;
        }
        Ok(())
    })
}

/// Reads a data file written by [`write()`] (or by hand in that layout). Each atom's type must be
/// one of `types` (1-based) and its diameter that type's; its mass comes from its density.
pub fn read(path: &Path, types: &[ParticleType]) -> Result<Particles, StartError> {
    let mut reader = Reader {
        path,
        types,
        particles: Particles::default(),
        index_of: std::collections::HashMap::new(),
        velocities: 0,
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| reader.error(None, format!("cannot read: {e}")))?;
    let mut atoms: Option<usize> = None;
    let mut section = "";
    for (n, raw) in text.lines().enumerate().skip(1) {
        let line_no = n + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["Atoms", ..] | ["Velocities"] => {
                section = words[0];
                continue;
            }
            [count, "atoms"] if section.is_empty() => {
                atoms = Some(count.parse().map_err(|_| {
                    reader.error(
                        Some(line_no),
                        format!("`{count} atoms`: not a whole number"),
                    )
                })?);
                continue;
            }
            _ if section.is_empty() => continue,
            _ => {}
        }
        let (id, numbers) = reader.row(line_no, section, line, &words)?;
        if section == "Atoms" {
            reader.atom(line_no, id, &numbers)?;
        } else {
            reader.velocity(line_no, id, &numbers)?;
        }
    }
    reader.finish(atoms)
}

/// The particles read so far from one start file.
struct Reader<'a> {
    path: &'a Path,
    types: &'a [ParticleType],
    particles: Particles,
    index_of: std::collections::HashMap<u32, usize>,
    velocities: usize,
}

impl Reader<'_> {
    fn error(&self, line: Option<usize>, message: String) -> StartError {
        StartError {
            file: self.path.to_path_buf(),
            line,
            message,
        }
    }

    /// A row of either section: seven finite numbers, the first an atom id.
    fn row(
        &self,
        line_no: usize,
        section: &str,
        line: &str,
        words: &[&str],
    ) -> Result<(u32, Vec<f64>), StartError> {
        let numbers: Vec<f64> = words
            .iter()
            .map(|w| w.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                self.error(
                    Some(line_no),
                    format!("{section}: `{line}` is not all numbers"),
                )
            })?;
        if numbers.len() != 7 || numbers.iter().any(|v| !v.is_finite()) {
            return Err(self.error(
                Some(line_no),
                format!("{section}: expected 7 finite numbers, got `{line}`"),
            ));
        }
        let id = numbers[0];
        if id < 1.0 || id.fract() != 0.0 || id > u32::MAX as f64 {
            return Err(self.error(
                Some(line_no),
                format!("atom id {id} is not a positive whole number"),
            ));
        }
        Ok((id as u32, numbers))
    }

    /// An Atoms row: `id type diameter density x y z`, of a class of the scene.
    fn atom(&mut self, line_no: usize, id: u32, numbers: &[f64]) -> Result<(), StartError> {
        let kind = numbers[1];
        let Some(t) = (kind.fract() == 0.0 && kind >= 1.0)
            .then(|| self.types.get(kind as usize - 1))
            .flatten()
        else {
            return Err(self.error(
                Some(line_no),
                format!(
                    "atom {id}: type {kind} is not a particle class (1 to {})",
                    self.types.len()
                ),
            ));
        };
        let (d, rho) = (numbers[2], numbers[3]);
        if (0.5 * d - t.radius).abs() > 1e-12 * t.radius {
            return Err(self.error(
                Some(line_no),
                format!(
                    "atom {id}: diameter {d} differs from class `{}`'s {}",
                    t.name,
                    2.0 * t.radius
                ),
            ));
        }
        // NaN is refused too.
        if rho.is_nan() || rho <= 0.0 {
            return Err(self.error(
                Some(line_no),
                format!("atom {id}: density must be positive, got {rho}"),
            ));
        }
        if self.index_of.insert(id, self.particles.len()).is_some() {
            return Err(self.error(Some(line_no), format!("atom {id} appears twice")));
        }
        let x = Vec3::new(numbers[4], numbers[5], numbers[6]);
        let radius = t.radius;
        self.particles.push(
            id,
            kind as u16 - 1,
            radius,
            rho * sphere_volume(radius),
            x,
            Vec3::zeros(),
        );
        Ok(())
    }

    /// A Velocities row: `id vx vy vz wx wy wz`, of an atom listed before.
    fn velocity(&mut self, line_no: usize, id: u32, numbers: &[f64]) -> Result<(), StartError> {
        let Some(&i) = self.index_of.get(&id) else {
            return Err(self.error(
                Some(line_no),
                format!("velocities of atom {id}, which Atoms does not list"),
            ));
        };
        self.particles.v[i] = Vec3::new(numbers[1], numbers[2], numbers[3]);
        self.particles.omega[i] = Vec3::new(numbers[4], numbers[5], numbers[6]);
        self.velocities += 1;
        Ok(())
    }

    /// The particles, when the header's count and the Velocities section agree with them.
    fn finish(self, atoms: Option<usize>) -> Result<Particles, StartError> {
        let n = self.particles.len();
        match atoms {
            None => Err(self.error(None, "no `N atoms` line in the header".into())),
            Some(header) if header != n => Err(self.error(
                None,
                format!("the header says {header} atoms, the Atoms section has {n}"),
            )),
            Some(_) if self.velocities != 0 && self.velocities != n => Err(self.error(
                None,
                format!("Velocities lists {} of the {n} atoms", self.velocities),
            )),
            Some(_) => Ok(self.particles),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_written_start_reads_back_to_the_last_bits() {
        let types = vec![
            ParticleType {
                name: "small".into(),
                material: 0,
                radius: 2.5e-3,
                mass: 9.35e-5,
            },
            ParticleType {
                name: "large".into(),
                material: 0,
                radius: 5e-3,
                mass: 7.21e-4,
            },
        ];
        let mut p = Particles::default();
        p.push(
            3,
            1,
            5e-3,
            7.21e-4,
            Vec3::new(0.1, -0.2, 0.3),
            Vec3::new(1e-3, 0.0, -2.0),
        );
        p.push(
            7,
            0,
            2.5e-3,
            9.35e-5,
            Vec3::new(1.0 / 3.0, 0.0, 1e-17),
            Vec3::zeros(),
        );
        p.omega[0] = Vec3::new(0.5, -0.25, 3.0);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("start.data");
        write(
            &path,
            "test",
            &p,
            3,
            (Vec3::repeat(-1.0), Vec3::repeat(1.0)),
        )
        .unwrap();
        let q = read(&path, &types).unwrap();
        assert_eq!(q.id, p.id);
        assert_eq!(q.kind, p.kind);
        assert_eq!(q.x, p.x);
        assert_eq!(q.v, p.v);
        assert_eq!(q.omega, p.omega);
        for (a, b) in q.mass.iter().zip(&p.mass) {
            assert!((a - b).abs() <= 4.0 * f64::EPSILON * b, "{a} vs {b}");
        }
    }

    #[test]
    fn bad_lines_are_named() {
        let types = vec![ParticleType {
            name: "small".into(),
            material: 0,
            radius: 2.5e-3,
            mass: 1e-4,
        }];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.data");
        let case = |body: &str| {
            std::fs::write(&path, body).unwrap();
            read(&path, &types).unwrap_err().to_string()
        };
        let e = case("t\n\n1 atoms\n\nAtoms\n\n1 2 5e-3 1000 0 0 0\n");
        assert!(
            e.ends_with("bad.data:7: atom 1: type 2 is not a particle class (1 to 1)"),
            "{e}"
        );
        let e = case("t\n\n1 atoms\n\nAtoms\n\n1 1 6e-3 1000 0 0 0\n");
        assert!(e.contains(":7: atom 1: diameter 0.006 differs"), "{e}");
        let e = case("t\n\n2 atoms\n\nAtoms\n\n1 1 5e-3 1000 0 0 0\n");
        assert!(
            e.contains("the header says 2 atoms, the Atoms section has 1"),
            "{e}"
        );
        let e = case("t\n\n1 atoms\n\nAtoms\n\n1 1 5e-3 1000 0 zero 0\n");
        assert!(
            e.contains(":7: Atoms: `1 1 5e-3 1000 0 zero 0` is not all numbers"),
            "{e}"
        );
    }
}
