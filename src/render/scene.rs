//! The scene's bodies at a configuration, as point clouds or lit surfaces seen from a few
//! viewpoints (the paper's Figs. 4 and 15), with the closest pair and its distance marked.

use super::legend::{distinct_colours, Legend, Mark};
use super::raster::{shade, Camera, DepthCanvas, Viewport};
use super::{draw_error, text, Canvas, Format};
use crate::collision::{body_triangles, Oracle};
use crate::scene::Scene;
use crate::{Error, Result};
use glam::DVec3;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A viewpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Its caption.
    pub name: &'static str,
    /// Degrees about +z from +x.
    pub azimuth: f64,
    /// Degrees above the x-y plane.
    pub elevation: f64,
}

impl View {
    /// Top, front, side and an oblique view.
    pub const STANDARD: [View; 4] = [
        View {
            name: "top (looking down z)",
            azimuth: -90.0,
            elevation: 90.0,
        },
        View {
            name: "front (looking along +y)",
            azimuth: -90.0,
            elevation: 0.0,
        },
        View {
            name: "side (looking along -x)",
            azimuth: 0.0,
            elevation: 0.0,
        },
        View {
            name: "oblique",
            azimuth: -60.0,
            elevation: 30.0,
        },
    ];
}

/// The closest pair at the configuration drawn.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosestPair {
    /// First body.
    pub a: String,
    /// Second body.
    pub b: String,
    /// Their point-cloud distance (m).
    pub distance: f64,
    /// The two closest points (world frame).
    pub points: [DVec3; 2],
}

const TILE: (u32, u32) = (640, 520);

/// How bodies are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BodyStyle {
    /// Their point clouds, nearer points brighter (the paper's Fig. 4).
    #[default]
    Points,
    /// Their collision surfaces, lit (the paper's Fig. 15).
    Meshes,
}

/// Renders the bodies of the oracle's scene at `config` (task units) from `views` into `out`
/// (PNG), with the closest pair by the oracle's method marked between its nearest points.
pub fn render_scene(
    oracle: &Oracle,
    config: &[f64],
    views: &[View],
    style: BodyStyle,
    out: &Path,
) -> Result<Option<ClosestPair>> {
    if Format::of(out)? != Format::Png {
        return Err(Error::Picture {
            path: out.into(),
            message: "scenes are raster pictures: write a .png".into(),
        });
    }
    let scene = oracle.scene();
    let poses = scene.link_poses(config);
    let clouds: Vec<Vec<DVec3>> = scene
        .bodies()
        .iter()
        .map(|b| {
            b.points
                .iter()
                .map(|&p| poses[b.link].transform_point3(p))
                .collect()
        })
        .collect();
    let closest = closest_pair(oracle, config);
    let columns = views.len().clamp(1, 2) as u32;
    let rows = (views.len() as u32).div_ceil(columns).max(1);
    let colours = distinct_colours(scene.bodies().len());
    let legend = legend(scene, config, closest.as_ref(), &colours, TILE.1 * rows);
    let mut canvas = Canvas::new(
        TILE.0 * columns + legend.width,
        (TILE.1 * rows).max(legend.height),
    );
    let bodies = PosedBodies {
        scene,
        poses: &poses,
        clouds: &clouds,
        colours: &colours,
    };
    let viewports: Vec<(Camera, Viewport)> = {
        let mut depth = DepthCanvas::new(&mut canvas);
        views
            .iter()
            .enumerate()
            .map(|(k, view)| {
                let (c, r) = (k as u32 % columns, k as u32 / columns);
                let rect = (c * TILE.0 + 20, r * TILE.1 + 45, TILE.0 - 40, TILE.1 - 65);
                bodies.draw(&mut depth, view, rect, style)
            })
            .collect()
    };
    canvas.draw(|root| {
        for (k, (view, (camera, view_port))) in views.iter().zip(&viewports).enumerate() {
            let (c, r) = (k as i32 % columns as i32, k as i32 / columns as i32);
            root.draw_text(
                view.name,
                &text(16.0),
                (c * TILE.0 as i32 + 20, r * TILE.1 as i32 + 14),
            )
            .map_err(draw_error)?;
            if let Some(pair) = &closest {
                mark_closest(&root, pair, camera, view_port)?;
            }
        }
        legend.draw(&root, ((TILE.0 * columns) as i32, 0))
    })?;
    canvas.save(out)?;
    Ok(closest)
}

/// A scene's bodies placed at one configuration: each link's pose and each body's cloud in
/// the world.
struct PosedBodies<'a> {
    scene: &'a Scene,
    poses: &'a [glam::DAffine3],
    clouds: &'a [Vec<DVec3>],
    /// Each body's colour, all different.
    colours: &'a [RGBColor],
}

impl PosedBodies<'_> {
    /// Draws the bodies seen from `view` into `rect` of the canvas (points or lit surfaces,
    /// by depth); the camera and the viewport it fitted.
    fn draw(
        &self,
        depth: &mut DepthCanvas<'_>,
        view: &View,
        rect: (u32, u32, u32, u32),
        style: BodyStyle,
    ) -> (Camera, Viewport) {
        let scene = self.scene;
        let camera = Camera::new(view.azimuth, view.elevation);
        let (mut lo, mut hi) = (
            (f64::INFINITY, f64::INFINITY),
            (f64::NEG_INFINITY, f64::NEG_INFINITY),
        );
        let (mut near, mut far) = (f64::NEG_INFINITY, f64::INFINITY);
        for s in self.clouds.iter().flatten().map(|&p| camera.project(p)) {
            lo = (lo.0.min(s.0), lo.1.min(s.1));
            hi = (hi.0.max(s.0), hi.1.max(s.1));
            near = near.max(s.2);
            far = far.min(s.2);
        }
        let view_port = Viewport::fit(lo, hi, rect);
        if style == BodyStyle::Meshes {
            let light = camera.light();
            for (b, body) in scene.bodies().iter().enumerate() {
                for t in body_triangles(body) {
                    let t = t.map(|v| self.poses[body.link].transform_point3(v));
                    let normal = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
                    // Surfaces are lit from both sides: mesh windings vary.
                    let facing = if normal.dot(camera.toward()) < 0.0 {
                        -normal
                    } else {
                        normal
                    };
                    let corner = |v: DVec3| {
                        let (x, y, z) = camera.project(v);
                        let (px, py) = view_port.pixel((x, y));
                        (px, py, z)
                    };
                    depth.triangle(
                        [corner(t[0]), corner(t[1]), corner(t[2])],
                        shade(self.colours[b], facing, light),
                    );
                }
            }
            return (camera, view_port);
        }
        let radius = (view_port.scale() * scene.point_spacing() * 0.8).clamp(1.0, 3.0);
        for (b, cloud) in self.clouds.iter().enumerate() {
            let base = self.colours[b];
            for &p in cloud {
                let (x, y, z) = camera.project(p);
                // Nearer points brighter: depth read at a glance.
                let t = if near > far {
                    (z - far) / (near - far)
                } else {
                    1.0
                };
                let k = 0.55 + 0.45 * t;
                let c = RGBColor(
                    (base.0 as f64 * k) as u8,
                    (base.1 as f64 * k) as u8,
                    (base.2 as f64 * k) as u8,
                );
                depth.disc(view_port.pixel((x, y)), z, radius, c);
            }
        }
        (camera, view_port)
    }
}

/// The closest pair's segment and end points, in red, on one view.
fn mark_closest<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    pair: &ClosestPair,
    camera: &Camera,
    view_port: &Viewport,
) -> Result<()> {
    let px: Vec<(i32, i32)> = pair
        .points
        .iter()
        .map(|&p| {
            let (x, y, _) = camera.project(p);
            let (x, y) = view_port.pixel((x, y));
            (x.round() as i32, y.round() as i32)
        })
        .collect();
    root.draw(&PathElement::new(px.clone(), RED.stroke_width(3)))
        .map_err(draw_error)?;
    for p in &px {
        root.draw(&Circle::new(*p, 6, RED.stroke_width(2)))
            .map_err(draw_error)?;
    }
    // Each body of the pair named beside its point, on the side away from the other, so
    // that a reader sees which bodies are meant without the legend.
    for (k, name) in [&pair.a, &pair.b].into_iter().enumerate() {
        let (p, q) = (px[k], px[1 - k]);
        let width = super::legend::text_width(name, 13.0) as i32;
        let x = if p.0 >= q.0 {
            p.0 + 10
        } else {
            p.0 - 10 - width
        };
        let y = if p.1 >= q.1 { p.1 + 6 } else { p.1 - 20 };
        root.draw_text(name, &text(13.0).color(&RED), (x, y))
            .map_err(draw_error)?;
    }
    Ok(())
}

/// The legend: the bodies by colour, the configuration, and the closest pair, in as many
/// columns as `height` needs (a humanoid has dozens of bodies).
fn legend(
    scene: &Scene,
    config: &[f64],
    closest: Option<&ClosestPair>,
    colours: &[RGBColor],
    height: u32,
) -> Legend {
    let mut items: Vec<(Mark, String)> = scene
        .bodies()
        .iter()
        .zip(colours)
        .map(|(body, &c)| {
            (
                Mark::Swatch(c),
                format!("{} ({} points)", body.name, body.points.len()),
            )
        })
        .collect();
    items.extend(
        scene
            .axes()
            .iter()
            .zip(config)
            .map(|(a, v)| (Mark::Text, format!("{} = {v}", a.joint))),
    );
    if let Some(pair) = closest {
        items.push((Mark::Line(RED), format!("closest: {}--{}", pair.a, pair.b)));
        items.push((
            Mark::Text,
            format!(
                "{:.2} mm (delta {} mm)",
                pair.distance * 1e3,
                scene.safe_distance() * 1e3
            ),
        ));
    }
    Legend::new("bodies", items, height)
}

/// The checked pair with the smallest distance, and its two closest points.
fn closest_pair(oracle: &Oracle, config: &[f64]) -> Option<ClosestPair> {
    let scene = oracle.scene();
    let (distance, p) = (0..scene.pairs().len())
        .map(|p| (oracle.pair_distance(p, config), p))
        .min_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)))?;
    let pair = &scene.pairs()[p];
    let [a, b] = crate::explore::nearest_points(oracle, p, config);
    Some(ClosestPair {
        a: scene.bodies()[pair.a].name.clone(),
        b: scene.bodies()[pair.b].name.clone(),
        distance,
        points: [DVec3::from(a), DVec3::from(b)],
    })
}
