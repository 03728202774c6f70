//! The checks a parsed scene passes before anything is built from it, one function per table of
//! the file, each failure located by the path of the field at fault.

// Negated comparisons reject NaN along with out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use super::errors::{fault, Fault, Seg, Seg::*};
use super::schema::{InteractionSpec, SceneFile};
use super::Scene;
use wetdem_core::bridge::viscous::DAMPING_PER_STEP_LIMIT;

fn positive(path: Vec<Seg>, v: f64) -> Result<(), Fault> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(fault(path, format!("must be a positive number, got {v}")))
    }
}

impl Scene {
    pub(super) fn check(&self) -> Result<(), Fault> {
        let s = &self.file;
        check_materials(s)?;
        check_interactions(s)?;
        positive(vec![Key("contact"), Key("kn")], s.contact.kn)?;
        positive(
            vec![Key("contact"), Key("kt_over_kn")],
            s.contact.kt_over_kn,
        )?;
        check_particles(s)?;
        self.check_apparatus()?;
        check_run(s)?;
        check_liquid(s)?;
        self.check_lubrication_step()?;
        check_output(s)
    }

    /// The time step must resolve the lubrication of the smallest gap: the explicit step that
    /// follows the viscous law only while a particle loses at most its whole approach speed in
    /// one step (`bridge::viscous::DAMPING_PER_STEP_LIMIT`).
    fn check_lubrication_step(&self) -> Result<(), Fault> {
        let Some(l) = self.file.liquid.as_ref().filter(|_| self.is_moist()) else {
            return Ok(());
        };
        let viscous = l.laws().viscous;
        let dt = self.time_step();
        // The class that damps most, as the message's example.
        let worst = self
            .particle_types()
            .iter()
            .zip(&self.file.particles.class)
            .filter_map(|(t, c)| {
                viscous
                    .unresolved_damping(t.radius, t.mass, dt)
                    .map(|u| (u, c, t.mass))
            })
            .reduce(|a, b| if b.0.q > a.0.q { b } else { a });
        let Some((unresolved, class, class_mass)) = worst else {
            return Ok(());
        };
        let q = unresolved.q;
        let step = match self.file.run.dt {
            Some(_) => format!("`run.dt` below {:.3e} s", unresolved.largest_dt),
            None => format!(
                "`run.steps_per_contact` at {:.0} or more (the time step is the shortest contact \
                 time, from `contact.kn` and the restitutions, over `steps_per_contact`)",
                (self.file.run.steps_per_contact * q / DAMPING_PER_STEP_LIMIT).ceil()
            ),
        };
        Err(fault(
            vec![Key("liquid"), Key("viscosity")],
            format!(
                "{} Pa s is too viscous for the time step ({dt:.3e} s): at the closest gap a sphere \
                 of class `{}` would lose q = 6 pi viscosity r dt / (min_gap_factor mass) = {:.1} \
                 times its approach speed in one step (diameter {} m, mass {:.3e} kg, \
                 min_gap_factor {}), and the explicit step follows the lubrication law only up to \
                 {DAMPING_PER_STEP_LIMIT} (past 2 the motion grows without bound); take a viscosity \
                 below {:.3e} Pa s, `liquid.min_gap_factor` above {:.3e}, or {step}",
                viscous.eta,
                class.name,
                q,
                class.diameter,
                class_mass,
                viscous.s_min_factor,
                unresolved.largest_eta,
                unresolved.smallest_s_min_factor,
            ),
        ))
    }

    /// The materials the particles and the walls touch each other with need an
    /// `[[interaction]]` each; the apparatus must be buildable and hold the charge.
    fn check_apparatus(&self) -> Result<(), Fault> {
        let s = &self.file;
        let wall_material = &s.apparatus.wall_material;
        known(
            s,
            vec![Key("apparatus"), Key("wall_material")],
            wall_material,
        )?;
        let mut used: Vec<&str> = s
            .particles
            .class
            .iter()
            .map(|c| c.material.as_deref().unwrap_or(&s.particles.material))
            .collect();
        used.sort_unstable();
        used.dedup();
        for (a, &ma) in used.iter().enumerate() {
            for &mb in used[a..]
                .iter()
                .chain(std::iter::once(&wall_material.as_str()))
            {
                if self.interaction(ma, mb).is_none() {
                    return Err(fault(
                        vec![Key("interaction")],
                        format!("no [[interaction]] for materials `{ma}` and `{mb}`"),
                    ));
                }
            }
        }
        s.apparatus.geometry.check().map_err(|m| {
            let field = m.split_whitespace().next().unwrap_or("").to_string();
            fault(vec![Key("apparatus"), Name(field)], m)
        })?;
        // The charge is stacked in the feed bin, a sphere's width from its wall.
        let feed_bin = s.apparatus.geometry.feed_bin_diameter;
        for (k, c) in s.particles.class.iter().enumerate() {
            if 1.05 * c.diameter > feed_bin {
                return Err(fault(
                    vec![Key("particles"), Key("class"), Index(k), Key("diameter")],
                    format!(
                        "a sphere of {} m does not fit in the feed bin ({feed_bin} m across)",
                        c.diameter
                    ),
                ));
            }
        }
        positive(vec![Key("motion"), Key("frequency")], s.motion.frequency)
    }

    pub(super) fn interaction(&self, a: &str, b: &str) -> Option<&InteractionSpec> {
        self.file.interaction.iter().find(|it| {
            let [x, y] = &it.materials;
            (x == a && y == b) || (x == b && y == a)
        })
    }
}

fn known(s: &SceneFile, path: Vec<Seg>, name: &str) -> Result<(), Fault> {
    if s.materials.contains_key(name) {
        Ok(())
    } else {
        let list: Vec<&str> = s.materials.keys().map(String::as_str).collect();
        Err(fault(
            path,
            format!("unknown material `{name}` (materials: {})", list.join(", ")),
        ))
    }
}

fn check_materials(s: &SceneFile) -> Result<(), Fault> {
    for (name, m) in &s.materials {
        let at = |f: &'static str| vec![Key("materials"), Name(name.clone()), Key(f)];
        wetdem_core::bridge::contact_angle(m.contact_angle_deg)
            .map_err(|message| fault(at("contact_angle_deg"), message))?;
        if let Some(d) = m.density {
            positive(at("density"), d)?;
        }
    }
    Ok(())
}

fn check_interactions(s: &SceneFile) -> Result<(), Fault> {
    for (k, it) in s.interaction.iter().enumerate() {
        let at = |f: &'static str| vec![Key("interaction"), Index(k), Key(f)];
        for m in &it.materials {
            known(s, at("materials"), m)?;
        }
        if !(it.friction >= 0.0 && it.friction.is_finite()) {
            return Err(fault(
                at("friction"),
                format!("must be >= 0, got {}", it.friction),
            ));
        }
        if !(it.rolling_arm >= 0.0 && it.rolling_arm.is_finite()) {
            return Err(fault(
                at("rolling_arm"),
                format!("must be a length >= 0 in metres, got {}", it.rolling_arm),
            ));
        }
        if !(it.restitution > 0.0 && it.restitution <= 1.0) {
            return Err(fault(
                at("restitution"),
                format!("must lie in (0, 1], got {}", it.restitution),
            ));
        }
    }
    Ok(())
}

fn check_particles(s: &SceneFile) -> Result<(), Fault> {
    known(
        s,
        vec![Key("particles"), Key("material")],
        &s.particles.material,
    )?;
    if !(s.particles.scale > 0.0 && s.particles.scale <= 1.0) {
        return Err(fault(
            vec![Key("particles"), Key("scale")],
            format!("must lie in (0, 1], got {}", s.particles.scale),
        ));
    }
    if s.particles.class.is_empty() {
        return Err(fault(
            vec![Key("particles")],
            "needs at least one [[particles.class]]",
        ));
    }
    for (k, c) in s.particles.class.iter().enumerate() {
        let at = |f: &'static str| vec![Key("particles"), Key("class"), Index(k), Key(f)];
        positive(at("diameter"), c.diameter)?;
        if let Some(m) = c.mass {
            positive(at("mass"), m)?;
        }
        let material = c.material.as_deref().unwrap_or(&s.particles.material);
        if c.material.is_some() {
            known(s, at("material"), material)?;
        }
        if c.mass.is_none() && s.materials[material].density.is_none() {
            return Err(fault(
                at("mass"),
                format!("missing: give a mass per sphere or a density for material `{material}`"),
            ));
        }
    }
    Ok(())
}

fn check_run(s: &SceneFile) -> Result<(), Fault> {
    let at = |f: &'static str| vec![Key("run"), Key(f)];
    positive(at("duration"), s.run.duration)?;
    if !(s.run.release >= 0.0) {
        return Err(fault(at("release"), "must be a time >= 0"));
    }
    if let Some(dt) = s.run.dt {
        positive(at("dt"), dt)?;
    }
    positive(at("steps_per_contact"), s.run.steps_per_contact)?;
    positive(at("skin"), s.run.skin)
}

fn check_liquid(s: &SceneFile) -> Result<(), Fault> {
    if let Some(m) = &s.moisture {
        if !(m.percent >= 0.0 && m.percent < 100.0) {
            return Err(fault(
                vec![Key("moisture"), Key("percent")],
                format!("must lie in [0, 100), got {}", m.percent),
            ));
        }
        if m.percent > 0.0 && s.liquid.is_none() {
            return Err(fault(
                vec![Key("moisture")],
                "a moist scene needs a [liquid] table",
            ));
        }
    }
    let Some(l) = &s.liquid else { return Ok(()) };
    l.check()
        .map_err(|f| fault(vec![Key("liquid"), Key(f.field)], f.message))
}

fn check_output(s: &SceneFile) -> Result<(), Fault> {
    let at = |f: &'static str| vec![Key("output"), Key(f)];
    let o = &s.output;
    if !(o.sample_interval > 0.0) {
        return Err(fault(at("sample_interval"), "must be > 0"));
    }
    if !(o.dump_interval >= 0.0) {
        return Err(fault(at("dump_interval"), "must be >= 0 (0: no dumps)"));
    }
    if !(o.restart_interval >= 0.0) {
        return Err(fault(
            at("restart_interval"),
            "must be >= 0 (0: no restart files)",
        ));
    }
    Ok(())
}
