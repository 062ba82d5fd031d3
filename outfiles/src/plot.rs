//! SVG line plots: curves over one abscissa, ordinates on a left and optionally a right axis.

use crate::write_atomic;
use plotters::prelude::*;
use std::path::Path;

/// One curve of a plot: its legend name and its points (the caller leaves out non-finite ones).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
}

/// Where the legend box sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Legend {
    MiddleRight,
    LowerRight,
}

/// The look of a figure: each caller keeps its own (sizes in SVG pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Width and height.
    pub size: (u32, u32),
    /// Font size of the title.
    pub title_size: u32,
    /// Margin around the chart.
    pub margin: u32,
    /// Height of the x axis' label area.
    pub x_label_area: u32,
    /// Width of each y axis' label area.
    pub y_label_area: u32,
    /// The curves' colours (RGB), in turn: the left axis' curves first, then the right's.
    pub palette: &'static [(u8, u8, u8)],
    /// Length of a curve's line in the legend.
    pub legend_line: i32,
    /// Where the legend sits.
    pub legend: Legend,
    /// Opacity of the legend's white background.
    pub legend_opacity: f64,
    /// Radius of the point markers ([`LinePlot::markers`]).
    pub marker_radius: u32,
}

/// A figure: `left` on the left ordinate axis, `right` (if any) on a second one at the right,
/// their legend names followed by " (right)". A range left `None` spans the curves' points
/// ([`padded_range`]): the abscissa over every curve, each ordinate over its own axis' curves.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinePlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub y_label_right: &'a str,
    pub left: Vec<Series>,
    pub right: Vec<Series>,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub y_range_right: Option<(f64, f64)>,
    /// A circle at every point besides the line.
    pub markers: bool,
}

/// The span of the finite `values`, 5 % wider on each side (a single value: ±max(1, 10 %));
/// (0, 1) if there is none.
pub fn padded_range(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        1.0f64.max(lo.abs() * 0.1)
    };
    (lo - pad, hi + pad)
}

impl LinePlot<'_> {
    /// Draws the figure in `style` and writes it to `path` ([`write_atomic`]); the error names
    /// the path.
    pub fn write_svg(&self, path: &Path, style: &Style) -> Result<(), String> {
        let svg = self
            .svg(style)
            .map_err(|e| format!("{}: cannot draw: {e}", path.display()))?;
        write_atomic(path, svg)?;
        Ok(())
    }

    /// The figure as an SVG document.
    pub fn svg(&self, style: &Style) -> Result<String, String> {
        let mut svg = String::new();
        self.draw(SVGBackend::with_string(&mut svg, style.size), style)
            .map_err(|e| e.to_string())?;
        Ok(svg)
    }

    fn draw(&self, backend: SVGBackend, style: &Style) -> Result<(), DrawingAreaErrorKind<std::io::Error>> {
        let points = |s: &[Series]| s.iter().flat_map(|c| c.points.clone()).collect::<Vec<_>>();
        let (x0, x1) = self.x_range.unwrap_or_else(|| {
            let all = points(&self.left).into_iter().chain(points(&self.right));
            padded_range(all.map(|p| p.0))
        });
        let (l0, l1) = self
            .y_range
            .unwrap_or_else(|| padded_range(points(&self.left).into_iter().map(|p| p.1)));
        let (r0, r1) = self
            .y_range_right
            .unwrap_or_else(|| padded_range(points(&self.right).into_iter().map(|p| p.1)));
        let root = backend.into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(self.title, ("sans-serif", style.title_size))
            .margin(style.margin)
            .x_label_area_size(style.x_label_area)
            .y_label_area_size(style.y_label_area)
            .right_y_label_area_size(if self.right.is_empty() { 0 } else { style.y_label_area })
            .build_cartesian_2d(x0..x1, l0..l1)?
            .set_secondary_coord(x0..x1, r0..r1);
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .draw()?;
        let colour = |i: usize| {
            let (r, g, b) = style.palette[i % style.palette.len()];
            RGBColor(r, g, b)
        };
        let line = style.legend_line;
        for (i, s) in self.left.iter().enumerate() {
            let c = colour(i);
            chart
                .draw_series(LineSeries::new(s.points.clone(), c.stroke_width(2)))?
                .label(s.name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + line, y)], c));
            if self.markers {
                chart.draw_series(
                    s.points
                        .iter()
                        .map(|p| Circle::new(*p, style.marker_radius, c.filled())),
                )?;
            }
        }
        if !self.right.is_empty() {
            chart.configure_secondary_axes().y_desc(self.y_label_right).draw()?;
            for (i, s) in self.right.iter().enumerate() {
                let c = colour(self.left.len() + i);
                chart
                    .draw_secondary_series(LineSeries::new(s.points.clone(), c.stroke_width(2)))?
                    .label(format!("{} (right)", s.name))
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + line, y)], c));
                if self.markers {
                    chart.draw_secondary_series(
                        s.points
                            .iter()
                            .map(|p| Circle::new(*p, style.marker_radius, c.filled())),
                    )?;
                }
            }
        }
        chart
            .configure_series_labels()
            .position(match style.legend {
                Legend::MiddleRight => SeriesLabelPosition::MiddleRight,
                Legend::LowerRight => SeriesLabelPosition::LowerRight,
            })
            .background_style(WHITE.mix(style.legend_opacity))
            .border_style(BLACK)
            .draw()?;
        root.present()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const STYLE: Style = Style {
        size: (600, 400),
        title_size: 18,
        margin: 10,
        x_label_area: 40,
        y_label_area: 60,
        palette: &[(0, 0, 255), (255, 0, 0)],
        legend_line: 18,
        legend: Legend::MiddleRight,
        legend_opacity: 0.85,
        marker_radius: 4,
    };

    #[test]
    fn padded_ranges() {
        assert_eq!(padded_range([0.0, 10.0, f64::NAN]), (-0.5, 10.5));
        assert_eq!(padded_range([2.0]), (1.0, 3.0));
        assert_eq!(padded_range([50.0]), (45.0, 55.0));
        assert_eq!(padded_range(std::iter::empty()), (0.0, 1.0));
    }

    /// A plot with a right axis names both axes and every curve, the right ones marked.
    #[test]
    fn svg_has_both_axes_and_every_curve() {
        let p = LinePlot {
            title: "a title",
            x_label: "time_s",
            y_label: "force_N",
            y_label_right: "angle_rad",
            left: vec![Series {
                name: "Fz".into(),
                points: vec![(0.0, 1.0), (1.0, 2.0)],
            }],
            right: vec![Series {
                name: "theta".into(),
                points: vec![(0.0, 0.1), (1.0, 0.2)],
            }],
            markers: true,
            ..Default::default()
        };
        let svg = p.svg(&STYLE).unwrap();
        assert!(svg.starts_with("<svg"), "{svg}");
        for text in [
            "a title",
            "time_s",
            "force_N",
            "angle_rad",
            "Fz",
            "theta (right)",
            "<circle",
        ] {
            assert!(svg.contains(text), "no `{text}`");
        }
        let d = std::env::temp_dir().join(format!("outfiles_plot_{}", std::process::id()));
        let f = d.join("p.svg");
        p.write_svg(&f, &STYLE).unwrap();
        assert_eq!(std::fs::read_to_string(&f).unwrap(), svg);
        let _ = std::fs::remove_dir_all(&d);
    }
}
