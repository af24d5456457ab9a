//! Plots over time: each pair's clearance along a verified path (the paper's Fig. 21), and a
//! motion profile's positions, absolute and incremental (Fig. 20).

use super::{colour, draw_error, save_vector, text, tick, Vector};
use crate::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One pair's clearance at each sample.
#[derive(Debug, Clone, PartialEq)]
pub struct ClearanceTrace {
    /// The pair, `a-b`.
    pub name: String,
    /// Distance (m) per sample.
    pub distances: Vec<f64>,
}

/// Plots a replayed path's clearances ([`crate::verify::trace`]) against the path's own
/// clock: `times` gives each path configuration's time (linear within each motion); without
/// it the x axis counts path segments.
pub fn trace_plot(
    trace: &crate::verify::Trace,
    times: Option<&[f64]>,
    delta: f64,
    out: &Path,
) -> Result<()> {
    let (x, label): (Vec<f64>, &str) = match times {
        Some(t) if t.len() >= 2 => (
            trace
                .along
                .iter()
                .map(|&s| {
                    let k = (s.floor() as usize).min(t.len() - 2);
                    t[k] + (t[k + 1] - t[k]) * (s - k as f64)
                })
                .collect(),
            "time (s)",
        ),
        _ => (trace.along.clone(), "along the path (segments)"),
    };
    let traces: Vec<ClearanceTrace> = trace
        .pairs
        .iter()
        .enumerate()
        .map(|(p, (a, b))| ClearanceTrace {
            name: format!("{a}--{b}"),
            distances: trace.distances.iter().map(|row| row[p]).collect(),
        })
        .collect();
    clearance_plot(&x, &traces, delta, label, out)
}

/// Pairs drawn at most: the closest ones, so that the lines stay readable.
const SHOWN: usize = 8;

struct Clearances<'a> {
    times: &'a [f64],
    traces: Vec<&'a ClearanceTrace>,
    delta: f64,
    x_label: &'a str,
}

/// Plots the closest pairs' clearances (mm) against `times` with the safe distance `delta`
/// (m) as a line, into `out` (PNG or SVG).
pub fn clearance_plot(
    times: &[f64],
    traces: &[ClearanceTrace],
    delta: f64,
    x_label: &str,
    out: &Path,
) -> Result<()> {
    let least = |t: &ClearanceTrace| t.distances.iter().copied().fold(f64::INFINITY, f64::min);
    let mut order: Vec<&ClearanceTrace> = traces.iter().collect();
    order.sort_by(|x, y| least(x).total_cmp(&least(y)).then(x.name.cmp(&y.name)));
    order.truncate(SHOWN);
    save_vector(
        out,
        &Clearances {
            times,
            traces: order,
            delta,
            x_label,
        },
    )
}

impl Vector for Clearances<'_> {
    fn size(&self) -> (u32, u32) {
        (1100, 600)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).map_err(draw_error)?;
        let t1 = self.times.last().copied().unwrap_or(1.0).max(1e-9);
        let least = self
            .traces
            .iter()
            .map(|t| t.distances.iter().copied().fold(f64::INFINITY, f64::min))
            .fold(0.0, f64::max);
        // Up to a few times the largest minimum shown: far-apart stretches are cut off.
        let top = (least * 4.0).max(self.delta * 3.0) * 1e3;
        let mut chart = ChartBuilder::on(root)
            .caption(
                "minimum clearance of the closest pairs along the path",
                text(18.0),
            )
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..t1, 0.0..top)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc("clearance (mm)")
            .label_style(text(13.0))
            .x_label_formatter(&tick)
            .y_label_formatter(&tick)
            .axis_desc_style(text(15.0))
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .map_err(draw_error)?;
        for (k, trace) in self.traces.iter().enumerate() {
            let c = colour(k);
            chart
                .draw_series(LineSeries::new(
                    self.times
                        .iter()
                        .zip(&trace.distances)
                        .map(|(&t, &d)| (t, (d * 1e3).min(top))),
                    c.stroke_width(2),
                ))
                .map_err(draw_error)?
                .label(trace.name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3))
                });
        }
        let d = self.delta * 1e3;
        chart
            .draw_series(LineSeries::new([(0.0, d), (t1, d)], RED.stroke_width(2)))
            .map_err(draw_error)?
            .label(format!("safe distance {d} mm"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED.stroke_width(3)));
        chart
            .configure_series_labels()
            .label_font(text(13.0))
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(draw_error)
    }
}

struct Positions<'a> {
    times: &'a [f64],
    positions: &'a [Vec<f64>],
    names: &'a [String],
    unit: &'a str,
}

/// Plots a motion profile: each axis's absolute position against time, and below it the
/// incremental position (the start reset to zero), into `out` (PNG or SVG).
pub fn profile_plot(
    times: &[f64],
    positions: &[Vec<f64>],
    names: &[String],
    unit: &str,
    out: &Path,
) -> Result<()> {
    save_vector(
        out,
        &Positions {
            times,
            positions,
            names,
            unit,
        },
    )
}

impl Vector for Positions<'_> {
    fn size(&self) -> (u32, u32) {
        (1100, 900)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<()> {
        root.fill(&WHITE).map_err(draw_error)?;
        let (upper, lower) = root.split_vertically(450);
        let start = self.positions.first().cloned().unwrap_or_default();
        for (area, incremental) in [(upper, false), (lower, true)] {
            let value = |p: &[f64], k: usize| if incremental { p[k] - start[k] } else { p[k] };
            let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
            for p in self.positions {
                for k in 0..p.len() {
                    lo = lo.min(value(p, k));
                    hi = hi.max(value(p, k));
                }
            }
            if !(lo.is_finite() && hi.is_finite()) {
                (lo, hi) = (-1.0, 1.0);
            } else if hi <= lo {
                (lo, hi) = (lo - 1.0, lo + 1.0);
            }
            let pad = (hi - lo) * 0.05;
            let t1 = self.times.last().copied().unwrap_or(1.0).max(1e-9);
            let mut chart = ChartBuilder::on(&area)
                .caption(
                    if incremental {
                        "incremental positions (start = 0)"
                    } else {
                        "absolute positions"
                    },
                    text(17.0),
                )
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..t1, lo - pad..hi + pad)
                .map_err(draw_error)?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc(format!("position ({})", self.unit))
                .label_style(text(13.0))
                .x_label_formatter(&tick)
                .y_label_formatter(&tick)
                .axis_desc_style(text(15.0))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(draw_error)?;
            for (k, name) in self.names.iter().enumerate() {
                let c = colour(k);
                chart
                    .draw_series(LineSeries::new(
                        self.times
                            .iter()
                            .zip(self.positions)
                            .map(|(&t, p)| (t, value(p, k))),
                        c.stroke_width(2),
                    ))
                    .map_err(draw_error)?
                    .label(name.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(3))
                    });
            }
            chart
                .configure_series_labels()
                .label_font(text(13.0))
                .background_style(WHITE.mix(0.9))
                .border_style(BLACK)
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(draw_error)?;
        }
        Ok(())
    }
}
