//! Liquid in the native engine: per-particle liquid, the bridge store and wall liquid of
//! [`wetdem_core::liquid`], the transfer-ratio tables of [`wetdem_core::bridge::transfer`], and the liquid
//! distribution. Only a moist scene builds any of this.

use super::wall::Walls;
use wetdem_core::bridge::transfer::TransferTables;
use wetdem_core::liquid::{Laws, Liquid, WallSize};

/// The liquid state of a moist run.
#[derive(Clone, Debug)]
pub struct Wet {
    pub laws: Laws,
    pub liquid: Liquid,
    /// Liquid volume per particle \[m3\], aligned with the engine's particle arrays.
    pub particle_liquid: Vec<f64>,
    /// Contact angle per particle type \[rad\].
    pub theta_type: Vec<f64>,
    /// Contact angle and bridge size class per wall (the wall's index is its liquid `WallId`).
    pub wall_sites: Vec<(f64, WallSize)>,
    pub transfer: TransferTables,
    /// Liquid density [kg/m3], for masses.
    pub density: f64,
    /// Transfer ratios the tables could not give (no solution, or clamped to [0, 1]), per run.
    pub transfer_faults: usize,
    /// A bridge formed outside its capillary law's fit range.
    pub out_of_fit_range: bool,
    /// Largest gap at which two particles can form a bridge until the next neighbour build.
    pub formation_reach: f64,
}

/// What of [`Wet`] changes over a run (the rest comes from the scene).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct WetState {
    liquid: Liquid,
    particle_liquid: Vec<f64>,
    transfer_faults: usize,
    out_of_fit_range: bool,
}

impl Wet {
    /// The liquid of a run at its start: the particles holding `particle_liquid`, every wall
    /// of `walls` registered dry with its area, in wall order (so a wall's index is its
    /// `WallId`).
    pub fn new(
        laws: Laws,
        walls: &Walls,
        particle_liquid: Vec<f64>,
        theta_type: Vec<f64>,
        wall_sites: Vec<(f64, WallSize)>,
        transfer: TransferTables,
        density: f64,
    ) -> Wet {
        let mut liquid = Liquid::new();
        for w in &walls.walls {
            liquid.add_wall(w.area, 0.0);
        }
        Wet {
            laws,
            liquid,
            particle_liquid,
            theta_type,
            wall_sites,
            transfer,
            density,
            transfer_faults: 0,
            out_of_fit_range: false,
            formation_reach: f64::INFINITY,
        }
    }

    pub fn state(&self) -> WetState {
        WetState {
            liquid: self.liquid.clone(),
            particle_liquid: self.particle_liquid.clone(),
            transfer_faults: self.transfer_faults,
            out_of_fit_range: self.out_of_fit_range,
        }
    }

    pub fn restore(&mut self, state: WetState) {
        self.liquid = state.liquid;
        self.particle_liquid = state.particle_liquid;
        self.transfer_faults = state.transfer_faults;
        self.out_of_fit_range = state.out_of_fit_range;
    }

    /// Upper bound of the distance beyond touching at which any bridge of this run can act or
    /// form, given the particles' current liquid, recomputed at every neighbour-list build. A
    /// new bridge takes at most half of each partner's liquid (the spherical caps facing each
    /// other) plus a wall film's share, so its volume stays below the largest holding L_max plus
    /// that share; twice that covers liquid a particle gains back from ruptures before the next
    /// build. The bound is the rupture gap of the largest spheres at that volume (or of the
    /// largest live bridge), or the film-formation distance if larger.
    pub fn reach(&self, radii: &[f64]) -> f64 {
        let r_max = radii.iter().copied().fold(0.0, f64::max);
        let l_max = self.particle_liquid.iter().copied().fold(0.0, f64::max);
        let theta = self
            .theta_type
            .iter()
            .chain(self.wall_sites.iter().map(|(t, _)| t))
            .copied()
            .fold(0.0, f64::max);
        let bridge_max = self
            .liquid
            .bridges
            .sorted()
            .iter()
            .map(|(_, b)| b.volume)
            .fold(0.0, f64::max);
        let wall_film = self.thickest_wall_film();
        let wall_share = wall_film * std::f64::consts::PI * r_max * r_max;
        let volume = (2.0 * (l_max + wall_share)).max(bridge_max);
        let rupture = self.laws.rupture_gap_bound(r_max, theta, volume);
        let film = wetdem_core::bridge::film::thickness(r_max, 2.0 * l_max);
        let dynamic = if self.laws.rupture.dynamic { 2.0 } else { 1.0 };
        (dynamic * rupture).max(2.0 * film + wall_film)
    }

    fn thickest_wall_film(&self) -> f64 {
        self.liquid
            .walls()
            .iter()
            .map(|w| w.film())
            .fold(0.0, f64::max)
    }

    /// Largest gap at which a particle can form a bridge with a wall until the next neighbour
    /// build: its film (half of [`Wet::formation_reach`]'s two) plus the thickest wall film.
    pub fn wall_formation_reach(&self) -> f64 {
        match self.laws.formation {
            wetdem_core::bridge::FormationCriterion::Contact => 0.0,
            wetdem_core::bridge::FormationCriterion::Film => {
                0.5 * self.formation_reach + self.thickest_wall_film()
            }
        }
    }

    /// Largest film-formation gap between two particles until the next neighbour build (films
    /// of twice the largest holding, as in [`Wet::reach`]); contact formation needs gap <= 0.
    pub fn formation_reach(&self, radii: &[f64]) -> f64 {
        match self.laws.formation {
            wetdem_core::bridge::FormationCriterion::Contact => 0.0,
            wetdem_core::bridge::FormationCriterion::Film => {
                let l_max = self.particle_liquid.iter().copied().fold(0.0, f64::max);
                let r_min = radii.iter().copied().fold(f64::INFINITY, f64::min);
                // A thinner sphere carries a thicker film for the same liquid.
                2.0 * wetdem_core::bridge::film::thickness(r_min, 2.0 * l_max)
            }
        }
    }
}
