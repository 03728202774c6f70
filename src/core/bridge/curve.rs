//! Force-gap curves of one bridge pulled apart, for every closed-form law and for the exact
//! Young-Laplace bridge: what `wetdem bridge` prints and `wetdem validate` measures.

use super::capillary::CapillaryLaw;
use super::tables::{Family, YoungLaplace};
use super::young_laplace::{Branch, YoungLaplaceError};
use super::{CapillaryModel, Named, Pair, Relative, Rupture, Vec3, Viscous};
use std::fmt;
use std::str::FromStr;

/// A capillary law (the tabulated `young-laplace` one is named `young-laplace-table` here), or
/// the exact Young-Laplace bridge itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveModel {
    Law(CapillaryModel),
    YoungLaplace,
}

impl CurveModel {
    /// Every model, laws first, in the order of the curve columns.
    pub fn all() -> Vec<CurveModel> {
        CapillaryModel::all()
            .map(CurveModel::Law)
            .chain([CurveModel::YoungLaplace])
            .collect()
    }

    pub fn name(self) -> &'static str {
        match self {
            CurveModel::Law(CapillaryModel::YoungLaplace) => "young-laplace-table",
            CurveModel::Law(m) => m.name(),
            CurveModel::YoungLaplace => "young-laplace",
        }
    }
}

impl fmt::Display for CurveModel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for CurveModel {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let all = CurveModel::all();
        all.iter().copied().find(|m| m.name() == s).ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|m| m.name()).collect();
            format!(
                "unknown model `{s}` (expected one of: {}, or all)",
                names.join(", ")
            )
        })
    }
}

/// One pull-off experiment: the bridge, the liquid, and optionally a constant separation speed
/// whose viscous force is added to the capillary one.
#[derive(Clone, Copy, Debug)]
pub struct PullOff {
    pub pair: Pair,
    pub volume: f64,
    pub sigma: f64,
    /// Viscous law and separation speed (m/s) of the partners, if the pull is not quasi-static.
    pub viscous: Option<(Viscous, f64)>,
    /// The rupture law that ends the closed-form curves (Young-Laplace has its own).
    pub rupture: Rupture,
}

/// A model's solved curve: where it ends and how to evaluate it.
pub struct ModelCurve {
    pub model: CurveModel,
    pub rupture_gap: f64,
    source: Source,
}

enum Source {
    Law(CapillaryModel),
    Table(YoungLaplace),
    Exact(Box<Branch>),
}

impl PullOff {
    /// The closed-form laws' rupture gap (from [`PullOff::rupture`], static).
    pub fn law_rupture_gap(&self) -> f64 {
        self.rupture.gap(&self.pair, self.volume, 0.0)
    }

    /// Solves what `model` needs once (the Young-Laplace branch, or the table of the pair's
    /// family) and returns its curve. The table's curve ends at its own rupture gap.
    pub fn curve(&self, model: CurveModel) -> Result<ModelCurve, YoungLaplaceError> {
        Ok(match model {
            CurveModel::Law(CapillaryModel::YoungLaplace) => {
                let (family, r_1) = Family::of(&self.pair);
                let law = YoungLaplace::build_every(&[family]).map_err(|e| {
                    YoungLaplaceError::NoConvergence(format!("young-laplace table: {e}"))
                })?;
                let end = law.tables()[0].rupture_gap(self.volume / r_1.powi(3));
                ModelCurve {
                    model,
                    rupture_gap: end.map_or(self.law_rupture_gap(), |s| s * r_1),
                    source: Source::Table(law),
                }
            }
            CurveModel::Law(law) => ModelCurve {
                model,
                rupture_gap: self.law_rupture_gap(),
                source: Source::Law(law),
            },
            CurveModel::YoungLaplace => {
                let branch = Branch::solve(&self.pair, self.volume)?;
                ModelCurve {
                    model,
                    rupture_gap: branch.rupture_gap(),
                    source: Source::Exact(Box::new(branch)),
                }
            }
        })
    }

    /// The viscous force at `gap` while the partners separate, N, attractive positive.
    pub fn viscous_force(&self, gap: f64) -> f64 {
        match self.viscous {
            Some((viscous, speed)) => {
                let n = Vec3::new(1.0, 0.0, 0.0);
                let rel = Relative {
                    n,
                    v: -speed * n,
                    w_s: Vec3::zeros(),
                };
                viscous
                    .force(&self.pair, self.volume, gap, &rel)
                    .force_i
                    .dot(&n)
            }
            None => 0.0,
        }
    }

    /// The total force of `curve` at `gap` (N, attractive positive), or `None` past its rupture.
    pub fn force(&self, curve: &ModelCurve, gap: f64) -> Result<Option<f64>, YoungLaplaceError> {
        if gap > curve.rupture_gap {
            return Ok(None);
        }
        let capillary = match &curve.source {
            Source::Law(law) => law.force(&self.pair, self.volume, gap, self.sigma),
            Source::Table(law) => law.force(&self.pair, self.volume, gap, self.sigma),
            Source::Exact(branch) => match branch.force(gap, self.sigma) {
                Ok(f) => f,
                Err(YoungLaplaceError::Ruptured { .. }) => return Ok(None),
                Err(e) => return Err(e),
            },
        };
        Ok(Some(capillary + self.viscous_force(gap)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pull(speed: Option<f64>) -> PullOff {
        PullOff {
            pair: Pair::spheres(4e-3, 4e-3, 10f64.to_radians(), 10f64.to_radians()),
            volume: 5e-10,
            sigma: 0.021,
            viscous: speed.map(|v| {
                (
                    Viscous {
                        eta: 0.1,
                        ..Viscous::default()
                    },
                    v,
                )
            }),
            rupture: Rupture::default(),
        }
    }

    #[test]
    fn names_round_trip_and_unknown_names_are_listed() {
        for m in CurveModel::all() {
            assert_eq!(m.name().parse::<CurveModel>().unwrap(), m);
        }
        let err = "capillary".parse::<CurveModel>().unwrap_err();
        assert!(
            err.contains("young-laplace") && err.contains("rabinovich"),
            "{err}"
        );
    }

    #[test]
    fn separating_adds_an_attractive_viscous_force_and_curves_end_at_rupture() {
        let (slow, fast) = (pull(None), pull(Some(0.01)));
        for model in CurveModel::all() {
            let (a, b) = (slow.curve(model).unwrap(), fast.curve(model).unwrap());
            let s = 0.3 * a.rupture_gap;
            let (fa, fb) = (
                slow.force(&a, s).unwrap().unwrap(),
                fast.force(&b, s).unwrap().unwrap(),
            );
            assert!(fb > fa && fa > 0.0, "{model}: {fa} {fb}");
            assert_eq!(slow.force(&a, 1.0001 * a.rupture_gap).unwrap(), None);
        }
    }
}
