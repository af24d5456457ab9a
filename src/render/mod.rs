//! Pictures: 2-D sections of a C-space (rectangular, or circular for a wrapping axis), 3-D
//! sections as shaded voxels, the scene's bodies at a configuration, and plots of clearance
//! and motion profiles along a path. PNG always, SVG where the picture is vector work (slices
//! and plots).
//!
//! Text is drawn with a font compiled into the binary (DejaVu Sans, `assets/fonts`) through
//! plotters' `ab_glyph` path, so that pictures render on a machine without system fonts, and
//! PNGs are encoded by the `image` crate from our own pixel buffer, so that the same inputs
//! give the same bytes.

mod coordination;
mod legend;
mod plots;
mod raster;
mod scene;
mod slice;
mod volume;

pub use crate::cspace::section::{Section, UNKNOWN};
pub use coordination::{
    coordination_diagram, coordination_diagram_svg, coordination_pictures, timeline, timeline_svg,
};
pub use plots::{clearance_plot, profile_plot, trace_plot, ClearanceTrace};
pub use scene::{render_scene, BodyStyle, ClosestPair, View};
pub use slice::{render_slice, slice_layout, Placement, SliceLayout, SliceOptions, SliceStyle};
pub use volume::{render_volume_sheet, VolumeOptions};

use crate::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// The family name every picture's text asks for.
const FAMILY: &str = "sans-serif";

/// Registers the bundled font with plotters, once.
fn fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            plotters::style::register_font(FAMILY, style, FONT)
                .unwrap_or_else(|_| unreachable!("the bundled font is a valid TrueType font"));
        }
    });
}

/// A text style in the bundled font.
fn text(size: f64) -> TextStyle<'static> {
    fonts();
    TextStyle::from((FAMILY, size).into_font()).color(&BLACK)
}

/// A tick label: at most three decimals, no trailing zeros (`60`, `0.05`).
fn tick(v: &f64) -> String {
    let t = format!("{v:.3}");
    let t = t.trim_end_matches('0').trim_end_matches('.');
    if t == "-0" {
        "0".into()
    } else {
        t.into()
    }
}

/// Colours for pairs, in pair order: distinct on white and for most colour-blind readers
/// (Tableau 10, then its lighter half).
const PALETTE: [(u8, u8, u8); 20] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
    (174, 199, 232),
    (255, 187, 120),
    (152, 223, 138),
    (255, 152, 150),
    (197, 176, 213),
    (196, 156, 148),
    (247, 182, 210),
    (199, 199, 199),
    (219, 219, 141),
    (158, 218, 229),
];

/// The colour of series or pair `k`.
pub fn colour(k: usize) -> RGBColor {
    let (r, g, b) = PALETTE[k % PALETTE.len()];
    RGBColor(r, g, b)
}

/// Occupied cells whose blocking pair is not known (a file without factors).
const OCCUPIED: RGBColor = RGBColor(90, 90, 90);

/// The output format, from the file's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Portable Network Graphics.
    Png,
    /// Scalable Vector Graphics.
    Svg,
}

impl Format {
    /// `.png` or `.svg`; anything else is an error naming the file.
    pub fn of(path: &Path) -> Result<Format> {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("png") => Ok(Format::Png),
            Some(e) if e.eq_ignore_ascii_case("svg") => Ok(Format::Svg),
            _ => Err(Error::Picture {
                path: path.into(),
                message: "the picture's file name must end in .png or .svg".into(),
            }),
        }
    }
}

fn draw_error(e: impl std::fmt::Display) -> Error {
    Error::Picture {
        path: "render".into(),
        message: format!("drawing failed: {e}"),
    }
}

/// Writes `bytes` to `path` through a temporary file and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let partial = path.with_extension(format!(
        "{}.partial",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&partial, bytes).map_err(|e| Error::io(&partial, e))?;
    std::fs::rename(&partial, path).map_err(|e| Error::io(path, e))
}

/// An RGB picture being drawn.
pub(crate) struct Canvas {
    pub width: u32,
    pub height: u32,
    pub rgb: Vec<u8>,
}

impl Canvas {
    pub fn new(width: u32, height: u32) -> Self {
        Canvas {
            width,
            height,
            rgb: vec![255; width as usize * height as usize * 3],
        }
    }

    /// Draws with plotters on the pixels.
    pub fn draw<T>(
        &mut self,
        f: impl FnOnce(DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>) -> Result<T>,
    ) -> Result<T> {
        let root = BitMapBackend::with_buffer(&mut self.rgb, (self.width, self.height))
            .into_drawing_area();
        let out = f(root.clone())?;
        root.present().map_err(draw_error)?;
        Ok(out)
    }

    pub fn png(&self) -> Result<Vec<u8>> {
        use image::ImageEncoder;
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new(&mut out)
            .write_image(
                &self.rgb,
                self.width,
                self.height,
                image::ExtendedColorType::Rgb8,
            )
            .map_err(draw_error)?;
        Ok(out)
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        write_atomic(path, &self.png()?)
    }
}

/// A picture drawn with plotters on any backend: PNG or SVG.
trait Vector {
    fn size(&self) -> (u32, u32);
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> Result<()>;
}

/// Draws `picture` into `path`, PNG or SVG by its extension.
fn save_vector(path: &Path, picture: &impl Vector) -> Result<()> {
    let size = picture.size();
    match Format::of(path)? {
        Format::Png => {
            let mut canvas = Canvas::new(size.0, size.1);
            canvas.draw(|root| picture.draw(&root))?;
            canvas.save(path)
        }
        Format::Svg => write_atomic(path, vector_svg(picture)?.as_bytes()),
    }
}

fn vector_svg(picture: &impl Vector) -> Result<String> {
    fonts();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, picture.size()).into_drawing_area();
        picture.draw(&root)?;
        root.present().map_err(draw_error)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_drop_trailing_zeros() {
        assert_eq!(tick(&60.0), "60");
        assert_eq!(tick(&0.05), "0.05");
        assert_eq!(tick(&-0.0001), "0");
        assert_eq!(tick(&-10.5), "-10.5");
    }

    #[test]
    fn formats_come_from_the_extension() {
        assert_eq!(Format::of(Path::new("a.PNG")).unwrap(), Format::Png);
        assert_eq!(Format::of(Path::new("a.svg")).unwrap(), Format::Svg);
        assert!(Format::of(Path::new("a.jpg")).is_err());
    }
}
