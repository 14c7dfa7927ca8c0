//! Log-log figure grids (PNG) for the experiments, drawn with plotters and an embedded font.
//!
//! A figure is a grid of panels; each panel holds labelled series of `(x, y)` points, drawn as
//! lines with markers on logarithmic axes. Non-positive or non-finite points are left out (a
//! log axis cannot show them). The PNG is written to a temporary file beside the target and
//! renamed into place, so a failed draw leaves no partial figure.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

/// One line on a panel.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Points `(x, y)`.
    pub points: Vec<(f64, f64)>,
    /// Colour index into the figure palette (stable per method/sensor across panels).
    pub color: usize,
    /// Draw dashed (for bounds and reference lines).
    pub dashed: bool,
}

/// One panel of a figure.
#[derive(Clone, Debug)]
pub struct Panel {
    /// Panel caption.
    pub title: String,
    /// Its series.
    pub series: Vec<Series>,
}

/// A figure: a title, axis labels, and a `rows x cols` grid of panels (row-major).
#[derive(Clone, Debug)]
pub struct Figure {
    /// Figure title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Grid rows.
    pub rows: usize,
    /// Grid columns.
    pub cols: usize,
    /// Panels, row-major.
    pub panels: Vec<Panel>,
}

const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

static FONT: Once = Once::new();

fn ensure_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../assets/DejaVuSans.ttf");
        // An invalid embedded font would be a build defect; text then falls back to nothing.
        let _ = register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn usable(p: &(f64, f64)) -> bool {
    p.0.is_finite() && p.1.is_finite() && p.0 > 0.0 && p.1 > 0.0
}

/// Draws `fig` into a PNG at `path` (`width x height` pixels).
///
/// # Errors
/// A message naming the file when drawing or writing fails.
pub fn write_png(fig: &Figure, path: &Path, width: u32, height: u32) -> Result<(), String> {
    ensure_font();
    let tmp = path.with_extension("tmp.png");
    let draw = || -> Result<(), Box<dyn std::error::Error>> {
        let root = BitMapBackend::new(&tmp, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(&fig.title, ("sans-serif", 26))?;
        let areas = root.split_evenly((fig.rows.max(1), fig.cols.max(1)));
        for (area, panel) in areas.iter().zip(&fig.panels) {
            let pts = panel.series.iter().flat_map(|s| s.points.iter().filter(|p| usable(p)));
            let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
            for &(x, y) in pts {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
            if x0 > x1 {
                (x0, x1, y0, y1) = (1.0, 10.0, 1.0, 10.0);
            }
            let (x0, x1) = (x0 / 1.5, x1 * 1.5);
            let (y0, y1) = (y0 / 2.0, y1 * 2.0);
            let mut chart = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(42)
                .y_label_area_size(70)
                .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
            chart
                .configure_mesh()
                .x_desc(&fig.x_label)
                .y_desc(&fig.y_label)
                .x_label_formatter(&|v| format!("{v:.0e}"))
                .y_label_formatter(&|v| format!("{v:.0e}"))
                .label_style(("sans-serif", 14))
                .draw()?;
            for s in &panel.series {
                let color = PALETTE[s.color % PALETTE.len()];
                let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(usable).collect();
                if pts.is_empty() {
                    continue;
                }
                let style = color.stroke_width(2);
                if s.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(pts.clone(), 8, 5, style))?
                        .label(&s.label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
                } else {
                    chart
                        .draw_series(LineSeries::new(pts.clone(), style))?
                        .label(&s.label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], style));
                    chart.draw_series(pts.iter().map(|&p| Circle::new(p, 3, color.filled())))?;
                }
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .label_font(("sans-serif", 13))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }
        root.present()?;
        Ok(())
    };
    match draw() {
        Ok(()) => std::fs::rename(&tmp, path)
            .map_err(|e| format!("{}: cannot move figure into place: {e}", path.display())),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(format!("{}: cannot draw figure: {e}", path.display()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_a_png_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("f.png");
        let series = |c, k: f64| Series {
            label: format!("s{c}"),
            points: (0..7).map(|i| (10f64.powi(i - 3), k * 10f64.powi(i - 3))).collect(),
            color: c,
            dashed: c == 1,
        };
        let fig = Figure {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            rows: 1,
            cols: 2,
            panels: vec![
                Panel { title: "a".into(), series: vec![series(0, 1.0), series(1, 0.5)] },
                Panel { title: "b".into(), series: vec![] },
            ],
        };
        write_png(&fig, &path, 800, 400).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        assert!(!path.with_extension("tmp.png").exists());
        assert!(write_png(&fig, &dir.path().join("no/such/dir/f.png"), 100, 100).is_err());
    }
}
