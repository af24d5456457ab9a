//! A 2-D section as a picture: rectangular, or circular when the first axis wraps (angle =
//! the first axis, radius = the second, as the paper's Figs. 18–19), occupied cells coloured
//! by the pair that blocks them, with a legend, and a path with its start and goal on top.

use super::legend::{distinct_colours, fitted_title, Legend, Mark};
use super::{draw_error, save_vector, text, tick, Vector, OCCUPIED};
use crate::cspace::section::{Section, UNKNOWN};
use crate::cspace::Meta;
use crate::scene::{GridAxis, Unit};
use crate::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Rectangular or circular.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SliceStyle {
    /// Circular when the first axis wraps, rectangular otherwise.
    #[default]
    Auto,
    /// Axes as x and y.
    Rectangular,
    /// The first axis as the angle (counter-clockwise from the right), the second as the
    /// radius.
    Circular,
}

/// What a slice shows besides the cells.
#[derive(Debug, Clone, Default)]
pub struct SliceOptions {
    /// A path (configurations in task units, all axes) drawn projected on the section.
    pub path: Vec<Vec<f64>>,
    /// The title; by default the held axes' values.
    pub title: Option<String>,
}

/// The axis's label: its joint and unit.
pub(crate) fn axis_label(a: &GridAxis) -> String {
    format!("{} ({})", a.joint, a.unit.name())
}

/// `traverse2 = 160, elevation2 = 16`: the held axes.
pub(crate) fn held(axes: &[GridAxis], section: &Section) -> String {
    axes.iter()
        .enumerate()
        .filter(|(k, _)| !section.axes.contains(k))
        .map(|(k, a)| format!("{} = {}", a.joint, a.value(section.at[k])))
        .collect::<Vec<_>>()
        .join(", ")
}

struct Slice<'a> {
    axes: &'a [GridAxis],
    section: &'a Section,
    circular: bool,
    options: &'a SliceOptions,
    placement: std::cell::Cell<Option<Placement>>,
    /// Each label's colour: the pairs the section shows, each its own.
    colours: Vec<RGBColor>,
    legend: Legend,
}

/// Where a slice put its cells: the pixel of a point of the section (task units), for
/// callers and tests that look at the picture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Placement {
    /// `pixel = (x0 + sx * x, y0 + sy * y)`.
    Rectangular {
        /// Pixel x of value 0 on the first axis.
        x0: f64,
        /// Pixels per unit of the first axis.
        sx: f64,
        /// Pixel y of value 0 on the second axis.
        y0: f64,
        /// Pixels per unit of the second axis (negative: up).
        sy: f64,
    },
    /// Angle from the first axis (degrees, or its range mapped onto the turn), radius from
    /// the second.
    Circular {
        /// The centre's pixel.
        centre: (f64, f64),
        /// Radius (pixels) of the second axis's lower edge...
        inner: f64,
        /// ...and of its upper edge.
        outer: f64,
        /// The second axis's lower and upper edges (half a step beyond its ends).
        range: (f64, f64),
        /// The first axis's degrees per unit and the value at angle 0.
        angle: (f64, f64),
    },
}

impl Placement {
    /// The pixel (x right, y down) of the section point `(x, y)` (task units).
    pub fn pixel(&self, x: f64, y: f64) -> (i32, i32) {
        match *self {
            Placement::Rectangular { x0, sx, y0, sy } => {
                ((x0 + sx * x).round() as i32, (y0 + sy * y).round() as i32)
            }
            Placement::Circular {
                centre,
                inner,
                outer,
                range,
                angle,
            } => {
                let t = ((x - angle.1) * angle.0).to_radians();
                let r = inner + (y - range.0) / (range.1 - range.0) * (outer - inner);
                (
                    (centre.0 + r * t.cos()).round() as i32,
                    (centre.1 - r * t.sin()).round() as i32,
                )
            }
        }
    }
}

/// The plot's size; the legend beside it is as wide as its labels need.
const PLOT: (u32, u32) = (800, 760);

/// Renders the 2-D `section` of the C-space `meta` describes into `out` (PNG or SVG by extension), and says
/// where the cells went.
pub fn render_slice(
    meta: &Meta,
    section: &Section,
    style: SliceStyle,
    options: &SliceOptions,
    out: &Path,
) -> Result<Placement> {
    let slice = Slice::new(meta, section, style, options);
    save_vector(out, &slice)?;
    Ok(slice
        .placement
        .get()
        .unwrap_or_else(|| unreachable!("drawing a slice places it")))
}

/// How [`render_slice`] lays out its text and colours: what a test holds to the picture.
#[derive(Debug, Clone, PartialEq)]
pub struct SliceLayout {
    /// The picture's size (pixels).
    pub size: (u32, u32),
    /// Each text and its box (`x0, y0, x1, y1`, pixels): the title and the legend's labels.
    pub texts: Vec<(String, [i32; 4])>,
    /// Each pair the legend shows and its colour (RGB).
    pub colours: Vec<(String, (u8, u8, u8))>,
}

/// The layout [`render_slice`] draws `section` with.
pub fn slice_layout(
    meta: &Meta,
    section: &Section,
    style: SliceStyle,
    options: &SliceOptions,
) -> SliceLayout {
    let slice = Slice::new(meta, section, style, options);
    let (title, size) = slice.title();
    // The circular plot writes its title at the top left; the rectangular one's caption is
    // centred over the plot.
    let width = super::legend::text_width(&title, size) as i32;
    let x0 = if slice.circular {
        20
    } else {
        (PLOT.0 as i32 - width) / 2
    };
    let mut texts = vec![(title.clone(), [x0, 12, x0 + width, 12 + size as i32])];
    texts.extend(
        slice
            .legend
            .text_boxes()
            .into_iter()
            .map(|(t, [x0, y0, x1, y1])| {
                let dx = PLOT.0 as i32;
                (t, [x0 + dx, y0, x1 + dx, y1])
            }),
    );
    SliceLayout {
        size: slice.size(),
        texts,
        colours: section
            .present()
            .into_iter()
            .filter(|&l| l != UNKNOWN)
            .map(|l| {
                let c = slice.fill(l);
                (section.name(l).to_string(), (c.0, c.1, c.2))
            })
            .collect(),
    }
}

impl<'a> Slice<'a> {
    fn new(
        meta: &'a Meta,
        section: &'a Section,
        style: SliceStyle,
        options: &'a SliceOptions,
    ) -> Slice<'a> {
        let axes = &meta.axes;
        let circular = match style {
            SliceStyle::Auto => axes[section.axes[0]].wraps,
            SliceStyle::Rectangular => false,
            SliceStyle::Circular => true,
        };
        let present = section.present();
        let mut colours =
            vec![OCCUPIED; present.iter().map(|&l| l as usize + 1).max().unwrap_or(1)];
        for (&l, c) in present.iter().zip(distinct_colours(present.len())) {
            colours[l as usize] = c;
        }
        let mut items: Vec<(Mark, String)> = present
            .iter()
            .map(|&l| {
                let colour = if l == UNKNOWN {
                    OCCUPIED
                } else {
                    colours[l as usize]
                };
                (Mark::Swatch(colour), section.name(l).to_string())
            })
            .collect();
        items.push((Mark::Swatch(WHITE), "free".into()));
        if !options.path.is_empty() {
            items.push((Mark::Line(BLACK), "path".into()));
            items.push((Mark::Dot(GREEN), "start".into()));
            items.push((Mark::Cross(RED), "goal".into()));
        }
        Slice {
            axes,
            section,
            circular,
            options,
            placement: std::cell::Cell::new(None),
            colours,
            legend: Legend::new("blocked by", items, PLOT.1),
        }
    }

    /// The title, fitted to the plot, and its size.
    fn title(&self) -> (String, f64) {
        let title = self.options.title.clone().unwrap_or_else(|| {
            let held = held(self.axes, self.section);
            let axes = format!(
                "{} x {}",
                self.axes[self.section.axes[0]].joint, self.axes[self.section.axes[1]].joint,
            );
            if held.is_empty() {
                axes
            } else {
                format!("{axes} at {held}")
            }
        });
        fitted_title(&title, 18.0, PLOT.0 - 40)
    }
}

impl Slice<'_> {
    fn fill(&self, label: u16) -> RGBColor {
        if label == UNKNOWN {
            OCCUPIED
        } else {
            self.colours[label as usize]
        }
    }
}

impl Vector for Slice<'_> {
    fn size(&self) -> (u32, u32) {
        (PLOT.0 + self.legend.width, PLOT.1.max(self.legend.height))
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).map_err(draw_error)?;
        let (plot, legend) = root.split_horizontally(PLOT.0);
        let plot = plot.shrink((0, 0), PLOT);
        let title = self.title();
        if self.circular {
            self.circular_plot(&plot, &title)?;
        } else {
            self.rectangular_plot(&plot, &title)?;
        }
        self.legend.draw(&legend, (0, 0))
    }
}

/// The section's two values of configuration `c`.
/// A configuration's place on the section; a circular axis's value is taken back into its
/// grid's turn (paths are written unwrapped and may leave it).
fn project(section: &Section, axes: &[GridAxis], c: &[f64]) -> (f64, f64) {
    let on = |k: usize| {
        let a = &axes[k];
        match a.period() {
            Some(p) => a.start + (c[k] - a.start).rem_euclid(p),
            None => c[k],
        }
    };
    (on(section.axes[0]), on(section.axes[1]))
}

/// The path's moves as runs of points on the section, each axis's value in its grid's
/// range: every move the short way round on a circular axis, cut into `pieces` steps, and a
/// run ended where a step crosses a circular axis's seam, so that no line joins a seam's two
/// sides across the section (a move from -175 to 175 degrees is the 10 degrees through
/// 180, not 350 degrees back across everything in between).
fn path_runs(
    section_axes: &[usize],
    axes: &[GridAxis],
    path: &[Vec<f64>],
    pieces: usize,
) -> Vec<Vec<(f64, f64)>> {
    let (ax, ay) = (&axes[section_axes[0]], &axes[section_axes[1]]);
    let short = |a: &GridAxis, d: f64| match a.period() {
        Some(p) => (d + p / 2.0).rem_euclid(p) - p / 2.0,
        None => d,
    };
    let into = |a: &GridAxis, v: f64| match a.period() {
        Some(p) => a.start + (v - a.start).rem_euclid(p),
        None => v,
    };
    let half = |a: &GridAxis| a.count as f64 * a.step / 2.0;
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let on = |c: &[f64]| (into(ax, c[section_axes[0]]), into(ay, c[section_axes[1]]));
    for (k, c) in path.iter().enumerate() {
        let (x, y) = on(c);
        if k == 0 {
            run.push((x, y));
            continue;
        }
        let (x0, y0) = on(&path[k - 1]);
        let (dx, dy) = (short(ax, x - x0), short(ay, y - y0));
        for piece in 1..=pieces {
            let f = piece as f64 / pieces as f64;
            let p = (into(ax, x0 + dx * f), into(ay, y0 + dy * f));
            if let Some(&q) = run.last() {
                if (p.0 - q.0).abs() > half(ax) || (p.1 - q.1).abs() > half(ay) {
                    runs.push(std::mem::take(&mut run));
                }
            }
            run.push(p);
        }
    }
    runs.push(run);
    runs.retain(|r| !r.is_empty());
    runs
}

impl Slice<'_> {
    fn rectangular_plot<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        (title, size): &(String, f64),
    ) -> Result<()> {
        let (ax, ay) = (
            &self.axes[self.section.axes[0]],
            &self.axes[self.section.axes[1]],
        );
        let range = |a: &GridAxis| a.start - a.step / 2.0..a.value(a.count - 1) + a.step / 2.0;
        let mut chart = ChartBuilder::on(area)
            .caption(title, text(*size))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(range(ax), range(ay))
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(axis_label(ax))
            .y_desc(axis_label(ay))
            .label_style(text(13.0))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .axis_desc_style(text(15.0))
            .draw()
            .map_err(draw_error)?;
        // The mapping is linear: read it off the plot's two corners.
        let span = |a: &GridAxis| a.value(a.count - 1) - a.start + a.step;
        let (bx0, by0) = chart.backend_coord(&(range(ax).start, range(ay).start));
        let (bx1, by1) = chart.backend_coord(&(range(ax).end, range(ay).end));
        let sx = (bx1 - bx0) as f64 / span(ax);
        let sy = (by1 - by0) as f64 / span(ay);
        self.placement.set(Some(Placement::Rectangular {
            x0: bx0 as f64 - sx * range(ax).start,
            sx,
            y0: by0 as f64 - sy * range(ay).start,
            sy,
        }));
        let cells = (0..ax.count).flat_map(|i| (0..ay.count).map(move |j| (i, j)));
        chart
            .draw_series(cells.filter_map(|(i, j)| {
                let l = self.section.label(&[i, j]);
                (l != 0).then(|| {
                    let (x, y) = (ax.value(i), ay.value(j));
                    Rectangle::new(
                        [
                            (x - ax.step / 2.0, y - ay.step / 2.0),
                            (x + ax.step / 2.0, y + ay.step / 2.0),
                        ],
                        self.fill(l).filled(),
                    )
                })
            }))
            .map_err(draw_error)?;
        let path: Vec<(f64, f64)> = self
            .options
            .path
            .iter()
            .map(|c| project(self.section, self.axes, c))
            .collect();
        // A move across a circular axis's seam leaves one side and enters the other.
        for run in path_runs(&self.section.axes, self.axes, &self.options.path, 64) {
            chart
                .draw_series(LineSeries::new(run, BLACK.stroke_width(3)))
                .map_err(draw_error)?;
        }
        if let (Some(&s), Some(&g)) = (path.first(), path.last()) {
            chart
                .draw_series([Circle::new(s, 8, GREEN.filled())])
                .map_err(draw_error)?;
            chart
                .draw_series([Cross::new(g, 8, RED.stroke_width(4))])
                .map_err(draw_error)?;
        }
        Ok(())
    }

    /// The circular section. Long because the rings, the cells' wedges, the path (split at
    /// the seam) and the labels share one polar mapping and one drawing area, drawn in order.
    fn circular_plot<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        (title, size): &(String, f64),
    ) -> Result<()> {
        let (ax, ay) = (
            &self.axes[self.section.axes[0]],
            &self.axes[self.section.axes[1]],
        );
        area.draw_text(title, &text(*size), (20, 12))
            .map_err(draw_error)?;
        let (w, h) = area.dim_in_pixel();
        let (cx, cy) = (w as f64 / 2.0, h as f64 / 2.0 + 15.0);
        let outer = (w.min(h) as f64 / 2.0) - 60.0;
        let inner = outer * 0.25;
        let (r0, r1) = (
            ay.start - ay.step / 2.0,
            ay.value(ay.count - 1) + ay.step / 2.0,
        );
        let radius = |v: f64| inner + (v - r0) / (r1 - r0) * (outer - inner);
        let point = |angle_deg: f64, v: f64| -> (i32, i32) {
            let (t, r) = (angle_deg.to_radians(), radius(v));
            (
                (cx + r * t.cos()).round() as i32,
                (cy - r * t.sin()).round() as i32,
            )
        };
        // Angles in degrees; a prismatic first axis spans the full turn.
        let (degrees_per_unit, zero) = match ax.unit {
            Unit::Degree => (1.0, 0.0),
            Unit::Radian => (1f64.to_degrees(), 0.0),
            Unit::Metre => (
                360.0 / (ax.count as f64 * ax.step),
                ax.start - ax.step / 2.0,
            ),
        };
        let angle = |v: f64| -> f64 { (v - zero) * degrees_per_unit };
        self.placement.set(Some(Placement::Circular {
            centre: (cx, cy),
            inner,
            outer,
            range: (r0, r1),
            angle: (degrees_per_unit, zero),
        }));
        for i in 0..ax.count {
            for j in 0..ay.count {
                let l = self.section.label(&[i, j]);
                if l == 0 {
                    continue;
                }
                let (t0, t1) = (
                    angle(ax.value(i) - ax.step / 2.0),
                    angle(ax.value(i) + ax.step / 2.0),
                );
                let (v0, v1) = (ay.value(j) - ay.step / 2.0, ay.value(j) + ay.step / 2.0);
                let arc = 4;
                let mut corners: Vec<(i32, i32)> = (0..=arc)
                    .map(|k| point(t0 + (t1 - t0) * k as f64 / arc as f64, v0))
                    .collect();
                corners.extend(
                    (0..=arc)
                        .rev()
                        .map(|k| point(t0 + (t1 - t0) * k as f64 / arc as f64, v1)),
                );
                area.draw(&Polygon::new(corners, self.fill(l).filled()))
                    .map_err(draw_error)?;
            }
        }
        // Rings at the radial axis's ends and ticks, spokes every 30 degrees.
        let grey = RGBColor(160, 160, 160);
        let ring = |v: f64| -> Vec<(i32, i32)> { (0..=360).map(|d| point(d as f64, v)).collect() };
        for v in [r0, r1] {
            area.draw(&PathElement::new(ring(v), grey.stroke_width(1)))
                .map_err(draw_error)?;
        }
        let ticks = radial_ticks(ay);
        for &v in &ticks {
            area.draw(&PathElement::new(ring(v), grey.mix(0.5).stroke_width(1)))
                .map_err(draw_error)?;
            let (x, y) = point(90.0, v);
            area.draw_text(&format!("{v}"), &text(12.0), (x + 3, y - 14))
                .map_err(draw_error)?;
        }
        for d in (0..360).step_by(30) {
            let d = d as f64;
            area.draw(&PathElement::new(
                vec![point(d, r0), point(d, r1)],
                grey.stroke_width(1),
            ))
            .map_err(draw_error)?;
            let (x, y) = point(d, r1 + (r1 - r0) * 0.08);
            let label = match ax.unit {
                Unit::Degree => format!("{d}°"),
                Unit::Radian => format!("{:.2}", d.to_radians()),
                Unit::Metre => format!(
                    "{:.2}",
                    ax.start - ax.step / 2.0 + d / 360.0 * ax.count as f64 * ax.step
                ),
            };
            area.draw_text(&label, &text(13.0), (x - 14, y - 7))
                .map_err(draw_error)?;
        }
        area.draw_text(
            &format!("angle: {}   radius: {}", axis_label(ax), axis_label(ay)),
            &text(14.0),
            (20, h as i32 - 24),
        )
        .map_err(draw_error)?;
        // The path as arcs: each move the short way round on both axes, in pieces of at most
        // a degree of a full turn, split where it crosses the radial axis's seam (the inner
        // ring to the outer) or the angle's.
        let runs = path_runs(&self.section.axes, self.axes, &self.options.path, 360);
        for run in &runs {
            let pixels: Vec<(i32, i32)> = run.iter().map(|&(t, v)| point(angle(t), v)).collect();
            area.draw(&PathElement::new(pixels, BLACK.stroke_width(3)))
                .map_err(draw_error)?;
        }
        let ends = (
            runs.first().and_then(|r| r.first()),
            runs.last().and_then(|r| r.last()),
        );
        if let (Some(&(t0, v0)), Some(&(t1, v1))) = ends {
            area.draw(&Circle::new(point(angle(t0), v0), 8, GREEN.filled()))
                .map_err(draw_error)?;
            area.draw(&Cross::new(point(angle(t1), v1), 8, RED.stroke_width(4)))
                .map_err(draw_error)?;
        }
        Ok(())
    }
}

/// Round values inside the axis's range for the rings: about five of them.
fn radial_ticks(a: &GridAxis) -> Vec<f64> {
    let (lo, hi) = (a.start, a.value(a.count - 1));
    let raw = (hi - lo) / 5.0;
    let magnitude = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * magnitude)
        .find(|s| *s >= raw)
        .unwrap_or(raw);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Unit;

    fn circular(joint: &str) -> GridAxis {
        let axis = GridAxis::new(joint, Unit::Degree, -180.0, 165.0, 15.0);
        assert!(axis.wraps);
        axis
    }

    /// A move across both circular axes' seams goes the short way and is split there: no
    /// step of a run is longer than a piece of the move, and every point is in range.
    #[test]
    fn a_path_across_the_seams_is_split_there_not_drawn_across() {
        let axes = [circular("a"), circular("b")];
        let path = [vec![-170.0, -170.0], vec![170.0, 175.0]];
        let runs = path_runs(&[0, 1], &axes, &path, 40);
        assert!(runs.len() >= 2, "{runs:?}");
        for run in &runs {
            for w in run.windows(2) {
                assert!((w[1].0 - w[0].0).abs() <= 0.5 + 1e-9, "{w:?}");
                assert!((w[1].1 - w[0].1).abs() <= 0.375 + 1e-9, "{w:?}");
            }
            for p in run {
                assert!((-180.0..180.0).contains(&p.0) && (-180.0..180.0).contains(&p.1));
            }
        }
        let last = runs.last().unwrap().last().unwrap();
        assert!((last.0 - 170.0).abs() < 1e-9 && (last.1 - 175.0).abs() < 1e-9);
    }
}
