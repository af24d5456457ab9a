//! A 3-D section as shaded voxels from a chosen viewpoint (the paper's Figs. 16–17): the
//! faces of occupied cells that border free cells or the grid's edge, lit and depth-tested,
//! coloured by the pair that blocks them, in a unit cube per section.

use super::legend::{Legend, Mark};
use super::raster::{shade, Camera, DepthCanvas, Viewport};
use super::slice::{axis_label, held};
use super::{colour, draw_error, text, Canvas, Format, OCCUPIED};
use crate::cspace::section::{Section, UNKNOWN};
use crate::cspace::Meta;
use crate::{Error, Result};
use glam::DVec3;
use plotters::prelude::*;
use std::path::Path;

/// How a volume is seen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeOptions {
    /// Degrees about the vertical (third) axis from the first axis.
    pub azimuth: f64,
    /// Degrees above the plane of the first two axes.
    pub elevation: f64,
}

impl Default for VolumeOptions {
    fn default() -> Self {
        VolumeOptions {
            azimuth: -60.0,
            elevation: 30.0,
        }
    }
}

const TILE: (u32, u32) = (720, 620);

fn png_only(out: &Path) -> Result<()> {
    match Format::of(out)? {
        Format::Png => Ok(()),
        Format::Svg => Err(Error::Picture {
            path: out.into(),
            message: "volumes are raster pictures: write a .png".into(),
        }),
    }
}

/// Renders 3-D sections side by side (two per row up to four, then four per row) into
/// `out` (PNG), with one legend.
pub fn render_volume_sheet(
    meta: &Meta,
    sections: &[Section],
    options: &VolumeOptions,
    out: &Path,
) -> Result<()> {
    png_only(out)?;
    let columns = if sections.len() <= 4 {
        sections.len().clamp(1, 2)
    } else {
        4
    } as u32;
    let rows = (sections.len() as u32).div_ceil(columns).max(1);
    let mut entries: Vec<(RGBColor, String)> = Vec::new();
    for section in sections {
        for l in section.present() {
            let e = (fill(l), section.name(l).to_string());
            if !entries.contains(&e) {
                entries.push(e);
            }
        }
    }
    let items = entries
        .into_iter()
        .map(|(c, name)| (Mark::Swatch(c), name))
        .chain([(Mark::Swatch(WHITE), "free".to_string())])
        .collect();
    let legend = Legend::new("blocked by", items, TILE.1 * rows);
    let mut canvas = Canvas::new(
        TILE.0 * columns + legend.width,
        (TILE.1 * rows).max(legend.height),
    );
    let camera = Camera::new(options.azimuth, options.elevation);
    let mut labels = Vec::new();
    {
        let mut depth = DepthCanvas::new(&mut canvas);
        for (k, section) in sections.iter().enumerate() {
            let (c, r) = (k as u32 % columns, k as u32 / columns);
            let rect = (
                c * TILE.0 + 150,
                r * TILE.1 + 60,
                TILE.0 - 300,
                TILE.1 - 130,
            );
            labels.push(voxels(&mut depth, section, &camera, rect));
        }
    }
    let axes = &meta.axes;
    canvas.draw(|root| {
        for (k, (section, corners)) in sections.iter().zip(&labels).enumerate() {
            let (c, r) = (k as i32 % columns as i32, k as i32 / columns as i32);
            let (x0, y0) = (c * TILE.0 as i32, r * TILE.1 as i32);
            root.draw_text(&held(axes, section), &text(17.0), (x0 + 20, y0 + 14))
                .map_err(draw_error)?;
            // Each axis named along the outermost of its four edges (the lower one, or the
            // left one for a vertical axis, on a tie), pushed away from the cube's centre.
            let centre = corners.iter().fold((0.0, 0.0), |c, p| {
                (c.0 + p.0 as f64 / 8.0, c.1 + p.1 as f64 / 8.0)
            });
            for (d, &axis) in section.axes.iter().enumerate() {
                let a = &axes[axis];
                let (p, q) = (0..8usize)
                    .filter(|k| k & (1 << d) == 0)
                    .map(|k| (corners[k], corners[k | (1 << d)]))
                    .max_by(|x, y| {
                        let score = |(p, q): &((i32, i32), (i32, i32))| {
                            let mid = ((p.0 + q.0) as f64 / 2.0, (p.1 + q.1) as f64 / 2.0);
                            let out = (mid.0 - centre.0).hypot(mid.1 - centre.1);
                            (out.round(), mid.1 - mid.0)
                        };
                        let (sx, sy) = (score(x), score(y));
                        sx.0.total_cmp(&sy.0).then(sx.1.total_cmp(&sy.1))
                    })
                    .unwrap_or(((0, 0), (0, 0)));
                root.draw(&PathElement::new(vec![p, q], BLACK.stroke_width(2)))
                    .map_err(draw_error)?;
                let mid = ((p.0 + q.0) as f64 / 2.0, (p.1 + q.1) as f64 / 2.0);
                let away = (mid.0 - centre.0, mid.1 - centre.1);
                let norm = away.0.hypot(away.1).max(1.0);
                let label = format!("{}: {} to {}", axis_label(a), a.start, a.value(a.count - 1));
                let width = label.chars().count() as f64 * 7.5;
                let (dx, dy) = (away.0 / norm, away.1 / norm);
                let x = if dx.abs() < 0.3 {
                    mid.0 - width / 2.0
                } else if dx < 0.0 {
                    mid.0 + dx * 14.0 - width
                } else {
                    mid.0 + dx * 14.0
                };
                let vertical = (p.0 - q.0).abs() * 5 < (p.1 - q.1).abs();
                let at = if vertical {
                    // Above its upper end, where a long label has room.
                    let top = if p.1 < q.1 { p } else { q };
                    ((top.0 as f64 - width / 3.0) as i32, top.1 - 24)
                } else {
                    (x as i32, (mid.1 + dy * 22.0 - 7.0) as i32)
                };
                root.draw_text(&label, &text(14.0), at)
                    .map_err(draw_error)?;
            }
        }
        legend.draw(&root, ((TILE.0 * columns) as i32, 0))
    })?;
    canvas.save(out)
}

fn fill(label: u16) -> RGBColor {
    if label == UNKNOWN {
        OCCUPIED
    } else {
        colour(label as usize - 1)
    }
}

/// Draws the voxels of `section` into the pixel rectangle `rect`; returns where the unit
/// cube's corners landed (corner `k` at `(k & 1, k >> 1 & 1, k >> 2 & 1)`), in pixels.
fn voxels(
    depth: &mut DepthCanvas,
    section: &Section,
    camera: &Camera,
    rect: (u32, u32, u32, u32),
) -> Vec<(i32, i32)> {
    let n = [section.shape[0], section.shape[1], section.shape[2]];
    let corners: Vec<DVec3> = (0..8)
        .map(|k| DVec3::new((k & 1) as f64, ((k >> 1) & 1) as f64, ((k >> 2) & 1) as f64))
        .collect();
    let screen: Vec<(f64, f64, f64)> = corners.iter().map(|&c| camera.project(c)).collect();
    let lo = screen.iter().fold((f64::INFINITY, f64::INFINITY), |m, s| {
        (m.0.min(s.0), m.1.min(s.1))
    });
    let hi = screen
        .iter()
        .fold((f64::NEG_INFINITY, f64::NEG_INFINITY), |m, s| {
            (m.0.max(s.0), m.1.max(s.1))
        });
    let view = Viewport::fit(lo, hi, rect);
    let pixel = |p: DVec3| -> (f64, f64, f64) {
        let (x, y, z) = camera.project(p);
        let (px, py) = view.pixel((x, y));
        (px, py, z)
    };
    let size = DVec3::new(1.0 / n[0] as f64, 1.0 / n[1] as f64, 1.0 / n[2] as f64);
    let light = camera.light();
    let toward = camera.toward();
    let occupied = |i: i64, j: i64, k: i64| -> u16 {
        if i < 0 || j < 0 || k < 0 || i >= n[0] as i64 || j >= n[1] as i64 || k >= n[2] as i64 {
            0
        } else {
            section.label(&[i as usize, j as usize, k as usize])
        }
    };
    for i in 0..n[0] as i64 {
        for j in 0..n[1] as i64 {
            for k in 0..n[2] as i64 {
                let l = occupied(i, j, k);
                if l == 0 {
                    continue;
                }
                let base = DVec3::new(i as f64, j as f64, k as f64) * size;
                for axis in 0..3 {
                    for side in [0i64, 1] {
                        let mut normal = DVec3::ZERO;
                        normal[axis] = if side == 1 { 1.0 } else { -1.0 };
                        if normal.dot(toward) <= 0.0 {
                            continue;
                        }
                        let step = |d: usize| if d == axis { 2 * side - 1 } else { 0 };
                        if occupied(i + step(0), j + step(1), k + step(2)) != 0 {
                            continue;
                        }
                        let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                        let mut origin = base;
                        origin[axis] += side as f64 * size[axis];
                        let (mut du, mut dv) = (DVec3::ZERO, DVec3::ZERO);
                        du[u] = size[u];
                        dv[v] = size[v];
                        let q = [
                            pixel(origin),
                            pixel(origin + du),
                            pixel(origin + du + dv),
                            pixel(origin + dv),
                        ];
                        let c = shade(fill(l), normal, light);
                        depth.triangle([q[0], q[1], q[2]], c);
                        depth.triangle([q[0], q[2], q[3]], c);
                    }
                }
            }
        }
    }
    // The cube's edges, grey, hidden where voxels hide them.
    for k in 0..8usize {
        for d in 0..3 {
            if k & (1 << d) == 0 {
                let (a, b) = (pixel(corners[k]), pixel(corners[k | (1 << d)]));
                depth.line(a, b, 1.2, RGBColor(150, 150, 150));
            }
        }
    }
    corners
        .iter()
        .map(|&c| {
            let (x, y, _) = pixel(c);
            (x.round() as i32, y.round() as i32)
        })
        .collect()
}
