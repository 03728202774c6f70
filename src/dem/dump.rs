//! Run outputs in the formats other tools read: LIGGGHTS `dump custom` text (the layout
//! LIGGGHTS writes, so LIGGGHTS dump readers read it) and legacy VTK for ParaView.

use super::engine::Particles;
use super::wall::Walls;
use super::Vec3;
use std::io::{self, Write};
use std::path::Path;
use wetdem_core::liquid::{Bridge, BridgeKey};
use wetdem_core::output::write_atomic;

/// Columns of the particle dumps, in order.
pub const DUMP_COLUMNS: &str = "id type x y z vx vy vz radius mass liquid omegax omegay omegaz";

/// Writes one `dump custom` snapshot: types are 1-based as in LIGGGHTS, numbers in shortest
/// round-trip form. `liquid` is per particle (zeros for a dry run).
pub fn write_dump(
    path: &Path,
    step: u64,
    bounds: (Vec3, Vec3),
    p: &Particles,
    liquid: Option<&[f64]>,
) -> io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "ITEM: TIMESTEP\n{step}")?;
        writeln!(w, "ITEM: NUMBER OF ATOMS\n{}", p.len())?;
        writeln!(w, "ITEM: BOX BOUNDS ff ff ff")?;
        let (lo, hi) = bounds;
        for k in 0..3 {
            writeln!(w, "{} {}", lo[k], hi[k])?;
        }
        writeln!(w, "ITEM: ATOMS {DUMP_COLUMNS}")?;
        for i in 0..p.len() {
            let (x, v, o) = (p.x[i], p.v[i], p.omega[i]);
            let l = liquid.map_or(0.0, |l| l[i]);
            writeln!(
                w,
                "{} {} {} {} {} {} {} {} {} {} {} {} {} {}",
                p.id[i],
                p.kind[i] + 1,
                x.x,
                x.y,
                x.z,
                v.x,
                v.y,
                v.z,
                p.radius[i],
                p.mass[i],
                l,
                o.x,
                o.y,
                o.z
            )?;
        }
        Ok(())
    })
}

/// The legacy VTK header of a POLYDATA file of `what` at time `time`.
fn polydata_header<W: Write>(w: &mut W, what: &str, time: f64) -> io::Result<()> {
    writeln!(
        w,
        "# vtk DataFile Version 4.2\nwetdem {what} t = {time} s\nASCII\nDATASET POLYDATA"
    )
}

fn scalars<W: Write, T: std::fmt::Display>(
    w: &mut W,
    name: &str,
    kind: &str,
    values: impl Iterator<Item = T>,
) -> io::Result<()> {
    writeln!(w, "SCALARS {name} {kind} 1\nLOOKUP_TABLE default")?;
    for v in values {
        writeln!(w, "{v}")?;
    }
    Ok(())
}

/// Particles as VTK legacy polydata points with id, type, radius, velocity, angular velocity
/// and liquid (ParaView: glyph by `radius`).
pub fn write_particles_vtk(
    path: &Path,
    time: f64,
    p: &Particles,
    liquid: Option<&[f64]>,
) -> io::Result<()> {
    write_atomic(path, |w| {
        let n = p.len();
        polydata_header(w, "particles", time)?;
        writeln!(w, "POINTS {n} double")?;
        for x in &p.x {
            writeln!(w, "{} {} {}", x.x, x.y, x.z)?;
        }
        writeln!(w, "VERTICES {n} {}", 2 * n)?;
        for i in 0..n {
            writeln!(w, "1 {i}")?;
        }
        writeln!(w, "POINT_DATA {n}")?;
        scalars(w, "id", "int", p.id.iter())?;
        scalars(w, "type", "int", p.kind.iter().map(|k| k + 1))?;
        scalars(w, "radius", "double", p.radius.iter())?;
        scalars(
            w,
            "liquid",
            "double",
            (0..n).map(|i| liquid.map_or(0.0, |l| l[i])),
        )?;
        for (name, vs) in [("v", &p.v), ("omega", &p.omega)] {
            writeln!(w, "VECTORS {name} double")?;
            for v in vs {
                writeln!(w, "{} {} {}", v.x, v.y, v.z)?;
            }
        }
        Ok(())
    })
}

/// Active walls at time `t` as triangles (natural shapes tessellated), with per-cell wall index,
/// liquid film thickness and liquid volume (the wall's liquid spread in proportion to area).
pub fn write_walls_vtk(
    path: &Path,
    time: f64,
    walls: &Walls,
    wall_liquid: &[f64],
    wire_facets: usize,
    round_facets: usize,
) -> io::Result<()> {
    let mut tris: Vec<[Vec3; 3]> = Vec::new();
    let mut owner: Vec<usize> = Vec::new();
    for (k, wall) in walls
        .walls
        .iter()
        .enumerate()
        .filter(|(_, w)| w.active(time))
    {
        let shift = walls.groups[wall.group].displacement(time);
        let soup = walls.tessellate(k, wire_facets, round_facets);
        owner.extend(std::iter::repeat_n(k, soup.len()));
        tris.extend(soup.into_iter().map(|t| t.map(|v| v + shift)));
    }
    write_atomic(path, |w| {
        let n = tris.len();
        polydata_header(w, "walls", time)?;
        writeln!(w, "POINTS {} double", 3 * n)?;
        for t in &tris {
            for v in t {
                writeln!(w, "{} {} {}", v.x, v.y, v.z)?;
            }
        }
        writeln!(w, "POLYGONS {n} {}", 4 * n)?;
        for i in 0..n {
            writeln!(w, "3 {} {} {}", 3 * i, 3 * i + 1, 3 * i + 2)?;
        }
        writeln!(w, "CELL_DATA {n}")?;
        scalars(w, "wall", "int", owner.iter())?;
        let film = |k: usize| wall_liquid[k] / walls.walls[k].area;
        scalars(w, "liquid_film", "double", owner.iter().map(|&k| film(k)))?;
        let area = |t: &[Vec3; 3]| 0.5 * (t[1] - t[0]).cross(&(t[2] - t[0])).norm();
        scalars(
            w,
            "liquid",
            "double",
            owner.iter().zip(&tris).map(|(&k, t)| film(k) * area(t)),
        )?;
        Ok(())
    })
}

/// The liquid bridges at time `t` as line cells between their two partners (a particle's centre
/// and the other's, or the closest point of the wall element it sits on), each with its volume,
/// the first particle's share at rupture and its wall (-1 between particles): with the particles'
/// and walls' files, what ParaView needs to show where the liquid is (the paper's Fig. 11).
pub fn write_bridges_vtk(
    path: &Path,
    time: f64,
    p: &Particles,
    index_of: impl Fn(u64) -> usize,
    bridges: &[(BridgeKey, Bridge)],
    walls: &Walls,
) -> io::Result<()> {
    let ends: Vec<(Vec3, Vec3, i64)> = bridges
        .iter()
        .map(|(key, bridge)| match *key {
            BridgeKey::Particles(a, b) => (p.x[index_of(a)], p.x[index_of(b)], -1),
            BridgeKey::Wall(a, w) => {
                let i = index_of(a);
                let e = bridge.element as usize;
                let shift = walls.group_of(e).displacement(time);
                (
                    p.x[i],
                    walls.closest_point(e, &(p.x[i] - shift)) + shift,
                    w as i64,
                )
            }
        })
        .collect();
    write_atomic(path, |w| {
        let n = ends.len();
        polydata_header(w, "liquid bridges", time)?;
        writeln!(w, "POINTS {} double", 2 * n)?;
        for (a, b, _) in &ends {
            writeln!(w, "{} {} {}\n{} {} {}", a.x, a.y, a.z, b.x, b.y, b.z)?;
        }
        writeln!(w, "LINES {n} {}", 3 * n)?;
        for i in 0..n {
            writeln!(w, "2 {} {}", 2 * i, 2 * i + 1)?;
        }
        writeln!(w, "CELL_DATA {n}")?;
        scalars(w, "volume", "double", bridges.iter().map(|(_, b)| b.volume))?;
        scalars(
            w,
            "first_share",
            "double",
            bridges.iter().map(|(_, b)| b.first_share),
        )?;
        scalars(w, "wall", "int", ends.iter().map(|e| e.2))?;
        Ok(())
    })
}
