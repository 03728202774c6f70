//! Line and bar charts as PNG, for reports and run outputs. Written atomically (see [`wetdem_core::output`]).

use plotters::prelude::*;
use std::path::Path;
use wetdem_core::output::temp_sibling;

/// One curve of a chart.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    /// Draw the points as markers instead of joining them (reference data, exact solutions).
    pub markers: bool,
    /// Half-width of a shaded band around the line at each point (a seed spread); empty for none.
    pub band: Vec<f64>,
}

impl Series {
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            markers: false,
            band: Vec::new(),
        }
    }
    /// A line with a shaded band of `half_width` (one per point) around it, in its colour.
    pub fn band(label: impl Into<String>, points: Vec<(f64, f64)>, half_width: Vec<f64>) -> Self {
        Self {
            band: half_width,
            ..Self::line(label, points)
        }
    }
    pub fn markers(label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            points,
            markers: true,
            band: Vec::new(),
        }
    }
}

/// Titles and axis labels of a chart.
#[derive(Clone, Debug, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
}

#[derive(Debug, thiserror::Error)]
#[error("cannot draw {path}: {message}")]
pub struct PlotError {
    pub path: String,
    pub message: String,
}

/// Draws `series` into the PNG at `path` (900 x 600 pixels).
pub fn line_chart(path: &Path, chart: &Chart, series: &[Series]) -> Result<(), PlotError> {
    write_png(path, |tmp| draw(tmp, chart, series))
}

/// One group of bars: a value per category, with an error half-width each (zero for none).
#[derive(Clone, Debug)]
pub struct Bars {
    pub label: String,
    pub values: Vec<f64>,
    pub errors: Vec<f64>,
}

/// Draws grouped bars into the PNG at `path`: one slot per category (named in order on the x
/// axis description), one bar per group in each, with its error bar.
pub fn bar_chart(
    path: &Path,
    chart: &Chart,
    categories: &[String],
    groups: &[Bars],
) -> Result<(), PlotError> {
    write_png(path, |tmp| draw_bars(tmp, chart, categories, groups))
}

/// Runs `draw` into a temporary sibling of `path`, renamed into place once complete.
fn write_png(path: &Path, draw: impl FnOnce(&Path) -> Result<(), String>) -> Result<(), PlotError> {
    let fail = |message: String| PlotError {
        path: path.display().to_string(),
        message,
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    }
    let tmp = temp_sibling(path);
    let drawn = draw(&tmp).and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    drawn.map_err(|message| {
        let _ = std::fs::remove_file(&tmp);
        fail(message)
    })
}

type Frame<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// A white page with the title and room for the axes' labels, over `x` and `y`.
fn frame<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    title: &str,
    x: std::ops::Range<f64>,
    y: std::ops::Range<f64>,
) -> Result<Frame<'a, 'b>, String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(84)
        .build_cartesian_2d(x, y)
        .map_err(|e| e.to_string())
}

/// The series' labels in a box over the chart.
fn legend<'a, 'b: 'a>(ctx: &mut Frame<'a, 'b>) -> Result<(), String> {
    ctx.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

fn draw_bars(
    path: &Path,
    chart: &Chart,
    categories: &[String],
    groups: &[Bars],
) -> Result<(), String> {
    let top = groups
        .iter()
        .flat_map(|g| g.values.iter().zip(&g.errors).map(|(v, e)| v + e.max(0.0)))
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    if categories.is_empty() || groups.is_empty() || !top.is_finite() {
        return Err("no finite data points".into());
    }
    let n = categories.len() as f64;
    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    let e = |err: &dyn std::fmt::Display| err.to_string();
    let mut ctx = frame(
        &root,
        &chart.title,
        0.0..n,
        0.0..top.max(0.0) * 1.15 + f64::MIN_POSITIVE,
    )?;
    ctx.configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_desc(format!("{}: {}", chart.x_label, categories.join(", ")))
        .y_desc(&chart.y_label)
        .draw()
        .map_err(|x| e(&x))?;
    let width = 0.8 / groups.len() as f64;
    for (k, g) in groups.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let left = |i: usize| i as f64 + 0.1 + k as f64 * width;
        let bars = g
            .values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(|(i, &v)| {
                Rectangle::new([(left(i), 0.0), (left(i) + width * 0.9, v)], color.filled())
            });
        ctx.draw_series(bars)
            .map_err(|x| e(&x))?
            .label(&g.label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], color.filled()));
        let whiskers = g
            .values
            .iter()
            .zip(&g.errors)
            .enumerate()
            .filter(|(_, (v, e))| v.is_finite() && e.is_finite() && **e > 0.0)
            .map(|(i, (&v, &err))| {
                let x = left(i) + width * 0.45;
                PathElement::new(vec![(x, v - err), (x, v + err)], BLACK.stroke_width(2))
            });
        ctx.draw_series(whiskers).map_err(|x| e(&x))?;
    }
    legend(&mut ctx)?;
    root.present().map_err(|x| e(&x))
}

fn draw(path: &Path, chart: &Chart, series: &[Series]) -> Result<(), String> {
    let finite = series
        .iter()
        .flat_map(|s| {
            let edges = s
                .points
                .iter()
                .zip(&s.band)
                .flat_map(|(&(x, y), &h)| [(x, y - h), (x, y + h)]);
            s.points.iter().copied().chain(edges)
        })
        .filter(|(x, y)| x.is_finite() && y.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in finite {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !(x0 <= x1 && y0 <= y1) {
        return Err("no finite data points".into());
    }
    let pad = |lo: f64, hi: f64| {
        let span = if hi > lo {
            hi - lo
        } else {
            lo.abs().max(1e-300)
        };
        (lo - 0.04 * span, hi + 0.04 * span)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(y0, y1);

    let root = BitMapBackend::new(path, (900, 600)).into_drawing_area();
    let e = |err: &dyn std::fmt::Display| err.to_string();
    let mut ctx = frame(&root, &chart.title, x0..x1, y0..y1)?;
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .x_label_formatter(&|v| tick_label(*v, x1 - x0))
        .y_label_formatter(&|v| tick_label(*v, y1 - y0))
        .draw()
        .map_err(|x| e(&x))?;
    for (k, s) in series.iter().enumerate() {
        let color = Palette99::pick(k).to_rgba();
        let points = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        if !s.band.is_empty() {
            let upper = s.points.iter().zip(&s.band).map(|(&(x, y), h)| (x, y + h));
            let lower = s
                .points
                .iter()
                .zip(&s.band)
                .rev()
                .map(|(&(x, y), h)| (x, y - h));
            let outline: Vec<(f64, f64)> = upper
                .chain(lower)
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .collect();
            ctx.draw_series(std::iter::once(Polygon::new(
                outline,
                color.mix(0.2).filled(),
            )))
            .map_err(|x| e(&x))?;
        }
        let legend = move |(x, y): (i32, i32)| {
            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
        };
        if s.markers {
            ctx.draw_series(points.map(|p| Circle::new(p, 3, color.filled())))
                .map_err(|x| e(&x))?
                .label(&s.label)
                .legend(legend);
        } else {
            ctx.draw_series(LineSeries::new(points, color.stroke_width(2)))
                .map_err(|x| e(&x))?
                .label(&s.label)
                .legend(legend);
        }
    }
    if series.iter().any(|s| !s.label.is_empty()) {
        legend(&mut ctx)?;
    }
    root.present().map_err(|x| e(&x))
}

/// Plain decimals where the axis spans ordinary magnitudes (times, fractions), scientific
/// notation where it does not (forces in nN, gaps in um), with as many digits as the span needs.
fn tick_label(v: f64, span: f64) -> String {
    let magnitude = v.abs().max(span.abs());
    if v == 0.0 {
        "0".into()
    } else if (1e-2..1e5).contains(&magnitude) {
        let decimals = (2.0 - span.abs().log10().floor()).clamp(0.0, 6.0) as usize;
        format!("{v:.decimals$}")
    } else {
        format!("{v:.2e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_fit_the_axis() {
        assert_eq!(tick_label(0.25, 1.0), "0.25");
        assert_eq!(tick_label(1.2, 1.2), "1.20");
        assert_eq!(tick_label(150.0, 400.0), "150");
        assert_eq!(tick_label(3.1e-4, 3e-4), "3.10e-4");
        assert_eq!(tick_label(0.0, 3e-4), "0");
    }

    #[test]
    fn draws_a_png_and_refuses_empty_data() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.png");
        let chart = Chart {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
        };
        let s = Series::line(
            "square",
            (0..10).map(|i| (i as f64, (i * i) as f64)).collect(),
        );
        line_chart(
            &path,
            &chart,
            &[s, Series::markers("pts", vec![(1.0, 2.0)])],
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        let empty = Series::line("none", vec![(f64::NAN, 1.0)]);
        assert!(line_chart(&dir.path().join("d.png"), &chart, &[empty]).is_err());
        assert!(!dir.path().join("d.png").exists());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}
