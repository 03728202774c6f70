//! The Table 4 campaign: which runs it holds (cases by seeds), the scene of each, where its
//! outputs go, and the campaign's summary, one row per finished run. Running them is the
//! engines' business ([`crate::screening`], [`crate::liggghts`]); a campaign is resumable
//! because every run is: a finished run is kept, a stopped one resumes from its checkpoint.

pub mod figures;
pub mod paper;
mod results;

use crate::dem::scene::{Note, Scene, Setting};
use crate::output::write_csv;
use std::io::Write;
use std::path::{Path, PathBuf};

/// Table 4's cases.
pub const CASES: std::ops::RangeInclusive<usize> = 1..=18;

/// A run's record of its run time, beside its outputs.
pub const TIMING: &str = "timing.json";

#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    #[error("--cases: {0}")]
    Cases(String),
    #[error("{}: {message}", path.display())]
    Run { path: PathBuf, message: String },
    #[error(transparent)]
    Scene(#[from] crate::dem::scene::SceneError),
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

/// Parses a list of cases such as `1-18`, `2` or `1,2,7` or `1-3,10`.
pub fn parse_cases(text: &str) -> Result<Vec<usize>, CampaignError> {
    let number = |s: &str| -> Result<usize, CampaignError> {
        let n: usize = s
            .trim()
            .parse()
            .map_err(|_| CampaignError::Cases(format!("`{s}` is not a case number (1 to 18)")))?;
        if CASES.contains(&n) {
            Ok(n)
        } else {
            Err(CampaignError::Cases(format!(
                "Table 4 has cases 1 to 18, not {n}"
            )))
        }
    };
    let mut cases = Vec::new();
    for part in text.split(',') {
        match part.split_once('-') {
            Some((a, b)) => {
                let (a, b) = (number(a)?, number(b)?);
                if a > b {
                    return Err(CampaignError::Cases(format!("`{part}` runs backwards")));
                }
                cases.extend(a..=b);
            }
            None => cases.push(number(part)?),
        }
    }
    cases.sort_unstable();
    cases.dedup();
    Ok(cases)
}

/// The two scenes set the same values, whatever their comments and their keys left to
/// defaults.
fn same_settings(a: &Scene, b: &Scene) -> bool {
    toml::to_string(&a.file).ok() == toml::to_string(&b.file).ok()
}

/// What a campaign runs and how.
#[derive(Clone, Debug)]
pub struct Plan {
    pub cases: Vec<usize>,
    pub seeds: u64,
    /// `native` or `liggghts`: each engine's runs have a directory of their own.
    pub engine: String,
    /// Screening time after the release of the bed \[s\].
    pub duration: f64,
    /// Fraction of Table 2's charge.
    pub scale: f64,
    /// Time between two particle dumps \[s\].
    pub dump_interval: f64,
    /// Scene keys set in every case (`--set`).
    pub settings: Vec<Setting>,
    pub out: PathBuf,
}

/// One run of a campaign.
#[derive(Clone, Debug)]
pub struct RunSpec {
    pub case: usize,
    pub seed: u64,
    pub scene: Scene,
    pub dir: PathBuf,
}

impl RunSpec {
    pub fn is_finished(&self) -> bool {
        self.dir.join("summary.json").exists() && self.dir.join(TIMING).exists()
    }

    pub fn label(&self) -> String {
        format!("case {} seed {}", self.case, self.seed)
    }
}

impl Plan {
    /// Every run, seed by seed (the first seed of every case comes first: an unfinished
    /// campaign shows every case), each with its scene, checked against what an earlier call
    /// left in its directory.
    pub fn runs(&self) -> Result<Vec<RunSpec>, CampaignError> {
        let mut runs = Vec::new();
        for seed in 1..=self.seeds {
            for &case in &self.cases {
                let dir = self
                    .out
                    .join(&self.engine)
                    .join(format!("case{case:02}-s{seed}"));
                let mut scene = self.scene(case, seed)?;
                let earlier = dir.join("scene.toml");
                if let Ok(text) = std::fs::read_to_string(&earlier) {
                    // A later wetdem may spell the same scene otherwise (a default written out):
                    // the run resumes with the text it started with, which its checkpoint names.
                    match Scene::parse(&text, &earlier.display().to_string()) {
                        Ok(started) if same_settings(&started, &scene) => scene = started,
                        _ => {
                            return Err(CampaignError::Run {
                                path: earlier,
                                message: format!(
                                    "this run was started with another scene than case {case} seed {seed} of this campaign (another --duration, --scale, --dump-interval or --set, or a wetdem whose cases differ): use another --out, or move that run away"
                                ),
                            })
                        }
                    }
                }
                runs.push(RunSpec {
                    case,
                    seed,
                    scene,
                    dir,
                });
            }
        }
        Ok(runs)
    }

    /// The scene of `case` with this campaign's seed, duration, charge and dumps.
    fn scene(&self, case: usize, seed: u64) -> Result<Scene, CampaignError> {
        let scene = Scene::case(case).map_err(CampaignError::Cases)?;
        // The duration counts from the release the run will have, a --set one included.
        let release = scene.with_settings(&self.settings)?.file.run.release;
        // Rounded to the nanosecond so that the scene reads as written (0.45, not 0.44999...).
        let end = ((release + self.duration) * 1e9).round() / 1e9;
        let settings = [
            Setting::new("run.seed", seed as i64),
            Setting::new("run.duration", end),
            Setting::new("particles.scale", self.scale),
            Setting::new("output.dump_interval", self.dump_interval),
        ];
        let notes = [Note::new(
            "run.duration",
            &format!(
                "{} s of screening after the release at {release} s (`wetdem campaign --duration`;\nthe paper's \"20 s\", section 5.2).",
                self.duration
            ),
        )];
        let header = format!(
            "Generated by `wetdem campaign`: {}, seed {seed}, {} s of screening after the\nrelease, {} of the charge; the words from the paper beside the values are\nsrc/dem/scene/scenes/table4.toml's. SI units; angles in degrees.",
            scene.file.title.as_deref().unwrap_or_default(),
            self.duration,
            self.scale,
        );
        Ok(scene
            .derived(
                &settings,
                &notes,
                &header,
                &format!("<campaign case {case} seed {seed}>"),
            )?
            .with_settings(&self.settings)?)
    }

    /// The summary of the finished runs.
    pub fn summary_file(&self) -> PathBuf {
        self.out.join(format!("summary-{}.csv", self.engine))
    }

    /// Where `--so-far` writes the runs not finished, as far as their last checkpoints.
    pub fn so_far_dir(&self) -> PathBuf {
        self.out.join("so-far").join(&self.engine)
    }

    /// Where the figures go.
    pub fn figures_dir(&self) -> PathBuf {
        self.out.join(format!("figures-{}", self.engine))
    }

    /// The paper's statements checked on the finished runs.
    pub fn checks_file(&self) -> PathBuf {
        self.out.join(format!("checks-{}.md", self.engine))
    }

    /// Writes what the finished runs give: the summary, the figures and the paper's checks.
    pub fn write_results(&self, runs: &[RunSpec]) -> Result<(), CampaignError> {
        self.write_summary(runs)?;
        let cases = results::load_cases(runs)?;
        figures::write(&self.figures_dir(), &cases)?;
        let report = paper::report(&cases, &self.engine);
        crate::output::write_atomic(&self.checks_file(), |w| w.write_all(report.as_bytes()))?;
        Ok(())
    }

    /// Writes `summary.csv`: one row per finished run, with the final fraction retained in total
    /// and per class, t50 and t90 of the undersize after the release, where the liquid is at the
    /// end in the paper's three groups (Fig. 14, each a fraction of all liquid; bridges split as
    /// if they ruptured), the run time and the peak memory of its last sitting.
    fn write_summary(&self, runs: &[RunSpec]) -> Result<PathBuf, CampaignError> {
        let header = [
            "case",
            "seed",
            "engine",
            "moisture_percent",
            "t_end_s",
            "Y",
            "Y_small",
            "Y_near_mesh",
            "Y_large",
            "t50_s",
            "t90_s",
            "liquid_feed_side_outlet",
            "liquid_screen_and_coarse",
            "liquid_fines_and_bin",
            "run_time_s",
            "peak_memory_mib",
            "memory_half_way_mib",
            "memory_most_after_half_mib",
        ];
        let mut rows = Vec::new();
        for run in runs.iter().filter(|r| r.is_finished()) {
            rows.push(self.row(run)?);
        }
        let path = self.summary_file();
        write_csv(&path, &header, rows)?;
        Ok(path)
    }

    fn row(&self, run: &RunSpec) -> Result<Vec<String>, CampaignError> {
        let read_json = |name: &str| -> Result<serde_json::Value, CampaignError> {
            let path = run.dir.join(name);
            let text = std::fs::read_to_string(&path)?;
            serde_json::from_str(&text).map_err(|e| CampaignError::Run {
                path,
                message: e.to_string(),
            })
        };
        let summary = read_json("summary.json")?;
        let timing = read_json(TIMING)?;
        let release = run.scene.file.run.release;
        let number = |v: &serde_json::Value| v.as_f64().map_or(String::new(), |x| format!("{x}"));
        let after_release = |v: &serde_json::Value| {
            v.as_f64()
                .map_or(String::new(), |t| format!("{}", t - release))
        };
        let c = &summary["characteristics"];
        let mut row = vec![
            run.case.to_string(),
            run.seed.to_string(),
            self.engine.clone(),
            format!("{}", run.scene.moisture_percent()),
            format!("{}", run.scene.file.run.duration),
            number(&c["final_y"]),
        ];
        let classes = summary["classes"].as_array().cloned().unwrap_or_default();
        for name in ["small", "near-mesh", "large"] {
            let y = classes.iter().find(|k| k["label"] == name);
            row.push(y.map_or(String::new(), |k| number(&k["final_y"])));
        }
        row.push(after_release(&c["t50"]));
        row.push(after_release(&c["t90"]));
        match liquid_groups(&run.dir)? {
            Some(groups) => row.extend(groups.iter().map(|g| format!("{g}"))),
            None => row.extend([String::new(), String::new(), String::new()]),
        }
        row.push(number(&timing["run_seconds"]));
        for key in [
            "peak_memory_bytes",
            "memory_half_way_bytes",
            "memory_most_after_half_bytes",
        ] {
            row.push(
                timing[key]
                    .as_f64()
                    .map_or(String::new(), |b| format!("{:.1}", b / (1u64 << 20) as f64)),
            );
        }
        Ok(row)
    }
}

/// The paper's three groups of the liquid (Fig. 14), as in a run's summary.
pub const LIQUID_GROUPS: [&str; 3] = [
    "feed bin, side walls and outlet",
    "screen and coarse material",
    "fines and collecting bin",
];

/// The last row of the `liquid.csv` in run directory `dir` in the paper's three groups
/// ([`LIQUID_GROUPS`]), as fractions of the liquid at the start; `None` for a dry run.
///
/// Both engines take the spheres that reach the collecting bin out of the run, and their liquid
/// with them, so the dumps see little of the third group: it is the liquid at the start less
/// what the first two hold, which the engines' ledgers (balanced to 1e-10 or better) make
/// exact.
pub(crate) fn liquid_groups(dir: &Path) -> Result<Option<[f64; 3]>, CampaignError> {
    let path = dir.join("liquid.csv");
    let Ok(text) = std::fs::read_to_string(&path) else {
        return Ok(None);
    };
    let broken = |message: String| CampaignError::Run {
        path: path.clone(),
        message,
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let row = |line: &str| -> Result<Vec<f64>, CampaignError> {
        line.split(',')
            .map(|v| v.parse::<f64>().map_err(|e| broken(format!("`{v}`: {e}"))))
            .collect()
    };
    let rows: Vec<&str> = lines.collect();
    let (Some(first), Some(last)) = (rows.first(), rows.last()) else {
        return Err(broken("no rows".into()));
    };
    let held = |values: &[f64]| {
        let mut groups = [0.0; 2];
        let mut total = 0.0;
        for (name, value) in header.iter().zip(values) {
            match *name {
                "time" | "step" => continue,
                "particles above bin" | "wall screen" => groups[1] += value,
                "particles in bin" | "wall collecting_bin" => {}
                _ => groups[0] += value,
            }
            total += value;
        }
        (groups, total)
    };
    let (_, initial) = held(&row(first)?);
    if initial <= 0.0 {
        return Ok(None);
    }
    let ([apparatus, screen], _) = held(&row(last)?);
    let passed = initial - apparatus - screen;
    Ok(Some([apparatus, screen, passed].map(|g| g / initial)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One seed of `case`, a tenth of the charge, `duration` s after the release, into `out`.
    fn reduced(case: usize, duration: f64, out: &Path) -> Plan {
        Plan {
            cases: vec![case],
            seeds: 1,
            engine: "native".into(),
            duration,
            scale: 0.1,
            dump_interval: 0.5,
            settings: Vec::new(),
            out: out.into(),
        }
    }

    #[test]
    fn case_lists_take_ranges_and_lists_and_name_what_is_wrong() {
        assert_eq!(parse_cases("1-3,10").unwrap(), vec![1, 2, 3, 10]);
        assert_eq!(parse_cases("2,2,1").unwrap(), vec![1, 2]);
        assert_eq!(parse_cases("1-18").unwrap().len(), 18);
        for (bad, says) in [
            ("19", "not 19"),
            ("0-2", "not 0"),
            ("a", "`a`"),
            ("5-3", "backwards"),
        ] {
            let e = parse_cases(bad).unwrap_err().to_string();
            assert!(e.starts_with("--cases") && e.contains(says), "{e}");
        }
    }

    #[test]
    fn the_duration_counts_from_a_release_that_the_settings_move() {
        let plan = Plan {
            settings: vec![Setting::new("run.release", 0.7)],
            ..reduced(1, 2.0, &std::env::temp_dir())
        };
        let run = plan.scene(1, 1).unwrap().file.run;
        assert_eq!((run.release, run.duration), (0.7, 2.7));
    }

    #[test]
    fn a_run_resumes_with_its_own_text_of_the_same_scene_and_is_refused_another() {
        let work = tempfile::tempdir().unwrap();
        let plan = reduced(2, 1.0, work.path());
        let dir = work.path().join("native").join("case02-s1");
        std::fs::create_dir_all(&dir).unwrap();
        let written = plan.scene(2, 1).unwrap().source;
        // The run's scene says what the campaign set, and keeps what the case quotes.
        assert!(written.starts_with("# Generated by `wetdem campaign`: Table 4 case 2"));
        assert!(written.contains(
            "# 1 s of screening after the release at 0.35 s (`wetdem campaign --duration`;\n# the paper's \"20 s\", section 5.2).\nduration = 1.35\n"
        ));
        assert!(written.contains("peak to peak") && written.contains("seed = 1\n"));
        // As an earlier wetdem may have written it: another comment, a default written out.
        let earlier = written
            .replace("Generated by", "Written by")
            .replace("[liquid]\n", "[liquid]\nmin_gap_factor = 0.001\n");
        assert_ne!(earlier, written);
        std::fs::write(dir.join("scene.toml"), &earlier).unwrap();
        let runs = plan.runs().unwrap();
        assert_eq!(runs[0].scene.source, earlier);

        let other_seed = earlier.replace("seed = 1\n", "seed = 2\n");
        assert_ne!(other_seed, earlier);
        std::fs::write(dir.join("scene.toml"), other_seed).unwrap();
        let refused = plan.runs().unwrap_err().to_string();
        assert!(
            refused.contains("case02-s1/scene.toml") && refused.contains("another scene"),
            "{refused}"
        );

        // A sensitivity campaign: its settings in every run's scene, and its runs not taken
        // for the plain campaign's.
        let law = Plan {
            settings: vec!["liquid.capillary=young-laplace".parse().unwrap()],
            ..plan.clone()
        };
        let scene = law.scene(2, 1).unwrap();
        assert_eq!(
            scene.file.liquid.unwrap().capillary,
            crate::bridge::CapillaryModel::YoungLaplace
        );
        std::fs::write(dir.join("scene.toml"), &scene.source).unwrap();
        assert!(law.runs().is_ok());
        assert!(plan.runs().is_err());
    }
}
