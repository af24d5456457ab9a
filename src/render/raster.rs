//! A small z-buffered rasteriser for the 3-D pictures (voxels, point clouds), with an
//! orthographic camera. Written here because plotters draws 2-D shapes in call order: a
//! quarter of a million voxel faces need depth per pixel, which is a dozen lines.

use super::Canvas;
use glam::DVec3;
use plotters::style::RGBColor;

/// An orthographic camera looking at the origin from azimuth and elevation.
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    right: DVec3,
    up: DVec3,
    /// Toward the camera.
    toward: DVec3,
}

impl Camera {
    /// Azimuth about +z from +x, elevation above the x-y plane, both in degrees.
    pub fn new(azimuth: f64, elevation: f64) -> Self {
        let (a, e) = (azimuth.to_radians(), elevation.to_radians());
        let toward = DVec3::new(e.cos() * a.cos(), e.cos() * a.sin(), e.sin());
        let right = DVec3::new(-a.sin(), a.cos(), 0.0);
        Camera {
            right,
            up: toward.cross(right),
            toward,
        }
    }

    /// Screen coordinates (right, up) and depth (larger is nearer).
    pub fn project(&self, p: DVec3) -> (f64, f64, f64) {
        (p.dot(self.right), p.dot(self.up), p.dot(self.toward))
    }

    /// Toward the camera.
    pub fn toward(&self) -> DVec3 {
        self.toward
    }

    /// A light from over the viewer's left shoulder.
    pub fn light(&self) -> DVec3 {
        (self.toward + 0.6 * self.up - 0.4 * self.right).normalize()
    }
}

/// Maps screen coordinates into a pixel rectangle, keeping the aspect ratio.
#[derive(Debug, Clone, Copy)]
pub struct Viewport {
    scale: f64,
    offset: (f64, f64),
}

impl Viewport {
    /// Fits the screen-space box `lo..hi` into the pixel rectangle `(x, y, w, h)`.
    pub fn fit(lo: (f64, f64), hi: (f64, f64), rect: (u32, u32, u32, u32)) -> Self {
        let (x, y, w, h) = rect;
        let span = ((hi.0 - lo.0) / w as f64)
            .max((hi.1 - lo.1) / h as f64)
            .max(1e-12);
        let scale = 1.0 / span;
        let centre = ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0);
        Viewport {
            scale,
            offset: (
                x as f64 + w as f64 / 2.0 - centre.0 * scale,
                y as f64 + h as f64 / 2.0 + centre.1 * scale,
            ),
        }
    }

    /// Pixel coordinates (x right, y down) of screen coordinates.
    pub fn pixel(&self, s: (f64, f64)) -> (f64, f64) {
        (
            self.offset.0 + s.0 * self.scale,
            self.offset.1 - s.1 * self.scale,
        )
    }

    /// Pixels per screen unit.
    pub fn scale(&self) -> f64 {
        self.scale
    }
}

/// A canvas with a depth per pixel.
pub struct DepthCanvas<'c> {
    canvas: &'c mut Canvas,
    depth: Vec<f64>,
}

impl<'c> DepthCanvas<'c> {
    pub fn new(canvas: &'c mut Canvas) -> Self {
        let n = canvas.width as usize * canvas.height as usize;
        DepthCanvas {
            canvas,
            depth: vec![f64::NEG_INFINITY; n],
        }
    }

    fn plot(&mut self, x: i64, y: i64, depth: f64, colour: RGBColor) {
        let (w, h) = (self.canvas.width as i64, self.canvas.height as i64);
        if x < 0 || y < 0 || x >= w || y >= h {
            return;
        }
        let i = (y * w + x) as usize;
        if depth > self.depth[i] {
            self.depth[i] = depth;
            self.canvas.rgb[3 * i..3 * i + 3].copy_from_slice(&[colour.0, colour.1, colour.2]);
        }
    }

    /// Fills the triangle with pixel corners `p` (x, y, depth): pixel centres inside it.
    pub fn triangle(&mut self, p: [(f64, f64, f64); 3], colour: RGBColor) {
        let area = (p[1].0 - p[0].0) * (p[2].1 - p[0].1) - (p[2].0 - p[0].0) * (p[1].1 - p[0].1);
        if area.abs() < 1e-12 {
            return;
        }
        let x0 = p.iter().map(|q| q.0).fold(f64::INFINITY, f64::min).floor() as i64;
        let x1 = p
            .iter()
            .map(|q| q.0)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil() as i64;
        let y0 = p.iter().map(|q| q.1).fold(f64::INFINITY, f64::min).floor() as i64;
        let y1 = p
            .iter()
            .map(|q| q.1)
            .fold(f64::NEG_INFINITY, f64::max)
            .ceil() as i64;
        let (w, h) = (self.canvas.width as i64, self.canvas.height as i64);
        for y in y0.max(0)..=y1.min(h - 1) {
            for x in x0.max(0)..=x1.min(w - 1) {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let edge = |a: (f64, f64, f64), b: (f64, f64, f64)| {
                    (b.0 - a.0) * (py - a.1) - (px - a.0) * (b.1 - a.1)
                };
                let (w0, w1, w2) = (edge(p[1], p[2]), edge(p[2], p[0]), edge(p[0], p[1]));
                // Inside on either winding; shared edges are drawn by both triangles, and
                // the depth test settles them the same way every time.
                let inside =
                    (w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0) || (w0 <= 0.0 && w1 <= 0.0 && w2 <= 0.0);
                if inside {
                    let depth = (w0 * p[0].2 + w1 * p[1].2 + w2 * p[2].2) / area;
                    self.plot(x, y, depth, colour);
                }
            }
        }
    }

    /// A line `width` pixels wide between pixel points (x, y, depth), depth-tested a little
    /// in front of the surfaces it lies on.
    pub fn line(&mut self, a: (f64, f64, f64), b: (f64, f64, f64), width: f64, colour: RGBColor) {
        let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
        for k in 0..=steps {
            let t = k as f64 / steps as f64;
            self.disc(
                (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t),
                a.2 + (b.2 - a.2) * t + 1e-6,
                width / 2.0,
                colour,
            );
        }
    }

    /// A disc of `radius` pixels at depth `depth`.
    pub fn disc(&mut self, centre: (f64, f64), depth: f64, radius: f64, colour: RGBColor) {
        let r = radius.ceil() as i64;
        let (cx, cy) = (centre.0.floor() as i64, centre.1.floor() as i64);
        for dy in -r..=r {
            for dx in -r..=r {
                if ((dx * dx + dy * dy) as f64) <= radius * radius {
                    self.plot(cx + dx, cy + dy, depth, colour);
                }
            }
        }
    }
}

/// `c` lit by `light` on a surface facing `normal`: a quarter ambient, the rest diffuse.
pub fn shade(c: RGBColor, normal: DVec3, light: DVec3) -> RGBColor {
    let k = 0.35 + 0.65 * normal.dot(light).max(0.0);
    let f = |v: u8| ((v as f64 * k).round() as i64).clamp(0, 255) as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_camera_is_orthonormal_and_looks_down_from_above() {
        for (a, e) in [(-60.0, 30.0), (0.0, 0.0), (123.0, -45.0), (-90.0, 90.0)] {
            let c = Camera::new(a, e);
            for (u, v) in [(c.right, c.up), (c.up, c.toward), (c.toward, c.right)] {
                assert!(u.dot(v).abs() < 1e-12);
                assert!((u.length() - 1.0).abs() < 1e-12);
            }
        }
        // From straight above, +z is nearest and +x points right.
        let top = Camera::new(-90.0, 90.0);
        assert!(top.project(DVec3::Z).2 > top.project(DVec3::ZERO).2);
        assert!(top.project(DVec3::X).0 > 0.0);
    }

    #[test]
    fn triangles_fill_their_pixels_and_the_nearer_one_wins() {
        let mut canvas = Canvas::new(20, 20);
        {
            let mut d = DepthCanvas::new(&mut canvas);
            let far = RGBColor(255, 0, 0);
            let near = RGBColor(0, 0, 255);
            d.triangle([(0.0, 0.0, 0.0), (20.0, 0.0, 0.0), (0.0, 20.0, 0.0)], far);
            d.triangle(
                [(20.0, 20.0, 1.0), (0.0, 20.0, 1.0), (20.0, 0.0, 1.0)],
                near,
            );
            // Drawn later but farther: hidden.
            d.triangle(
                [(0.0, 0.0, -1.0), (20.0, 0.0, -1.0), (0.0, 20.0, -1.0)],
                RGBColor(0, 255, 0),
            );
        }
        let pixel = |x: usize, y: usize| &canvas.rgb[3 * (y * 20 + x)..3 * (y * 20 + x) + 3];
        assert_eq!(pixel(2, 2), [255, 0, 0]);
        assert_eq!(pixel(17, 17), [0, 0, 255]);
        // Every pixel is covered by one of the two halves.
        assert!(canvas
            .rgb
            .chunks(3)
            .all(|p| p != [255, 255, 255] && p != [0, 255, 0]));
    }

    #[test]
    fn viewports_keep_the_aspect_and_centre_the_box() {
        let v = Viewport::fit((-1.0, -1.0), (1.0, 1.0), (0, 0, 200, 100));
        assert_eq!(v.pixel((0.0, 0.0)), (100.0, 50.0));
        assert_eq!(v.pixel((1.0, 1.0)), (150.0, 0.0));
        assert_eq!(v.scale(), 50.0);
    }
}
