//! PNG (and PNM) maps: one pixel per cell, row 0 = the image's top row.
//!
//! Reading accepts any colour type and bit depth the `image` crate decodes; the pixel is converted
//! to luma (Rec. 709 weights, alpha ignored, 16-bit scaled to 8-bit) and a luma below 128 is an
//! obstacle (`docs/paper.md`). Writing produces an 8-bit greyscale PNG: obstacles 0 (black), free 255
//! (white). The encoder settings are fixed (the `image` crate's `CompressionType::Best` and
//! `FilterType::Adaptive`) and PNG carries no timestamp, so the same grid always gives the same bytes (for a given
//! `Cargo.lock`: another version of the `png`/deflate crates may compress differently).

use std::path::Path;

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{ExtendedColorType, ImageEncoder};

use crate::error::{Error, Result};
use crate::grid::OccupancyGrid;
use crate::io::atomic::write_bytes;

/// Luma values below this are obstacles.
pub const OBSTACLE_LUMA_BELOW: u8 = 128;

/// The largest image side the readers accept, in pixels.
pub const MAX_SIDE: u32 = 16_384;
/// The most memory an image decoder may allocate (256 MiB); larger images are errors.
pub const MAX_DECODE_BYTES: u64 = 256 << 20;

/// Reads a map image from `path` (PNG, or PGM/PPM/PBM).
///
/// Errors name the file: a missing file, a truncated or corrupt image, an empty image, an image
/// larger than [`MAX_SIDE`] on a side.
pub fn read_png(path: impl AsRef<Path>) -> Result<OccupancyGrid> {
    let path = path.as_ref();
    let bytes = crate::io::read_input(path, crate::io::MAX_IMAGE_FILE_BYTES)?;
    parse_png(&bytes, path)
}

/// Decodes an image held in memory; `path` only names the source in error messages. The format
/// is guessed from the content (PNG or PNM).
///
/// ```
/// use lfdnav_core::{Cell, OccupancyGrid};
/// use lfdnav_core::io::png::{encode_png, parse_png};
/// let mut g = OccupancyGrid::new(5, 4);
/// g.set_blocked(Cell::new(4, 0), true).unwrap();
/// let bytes = encode_png(&g).unwrap();
/// assert_eq!(parse_png(&bytes, "mem.png").unwrap(), g);
/// let err = parse_png(&bytes[..bytes.len() / 2], "cut.png").unwrap_err();
/// assert!(err.to_string().starts_with("cut.png"));
/// ```
pub fn parse_png(bytes: &[u8], path: impl AsRef<Path>) -> Result<OccupancyGrid> {
    let path = path.as_ref();
    let luma = decode_luma(bytes, path)?;
    let blocked = luma.as_raw().iter().map(|&v| v < OBSTACLE_LUMA_BELOW).collect();
    OccupancyGrid::from_cells(luma.width() as usize, luma.height() as usize, blocked)
}

/// Decodes any supported image to 8-bit luma, errors naming `path`.
pub(crate) fn decode_luma(bytes: &[u8], path: &Path) -> Result<image::GrayImage> {
    Ok(decode(bytes, path)?.to_luma8())
}

/// Decodes any supported image, errors naming `path` (line 0: images have no lines).
pub(crate) fn decode(bytes: &[u8], path: &Path) -> Result<image::DynamicImage> {
    let fail = |e: &dyn std::fmt::Display| Error::parse(path, 0, format!("cannot decode image: {e}"));
    let mut reader =
        image::ImageReader::new(std::io::Cursor::new(bytes)).with_guessed_format().map_err(|e| fail(&e))?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_SIDE);
    limits.max_image_height = Some(MAX_SIDE);
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| fail(&e))?;
    if img.width() == 0 || img.height() == 0 {
        return Err(Error::parse(path, 0, "image has no pixels"));
    }
    Ok(img)
}

/// Encodes `grid` as an 8-bit greyscale PNG (obstacle 0, free 255), deterministically.
pub fn encode_png(grid: &OccupancyGrid) -> Result<Vec<u8>> {
    let pixels: Vec<u8> = grid.cells().iter().map(|&b| if b { 0 } else { 255 }).collect();
    encode_grey(&pixels, grid.width(), grid.height())
}

/// Encodes 8-bit grey pixels (row-major) as a PNG with the fixed settings.
pub(crate) fn encode_grey(pixels: &[u8], width: usize, height: usize) -> Result<Vec<u8>> {
    encode_raw(pixels, width, height, ExtendedColorType::L8)
}

/// Encodes 8-bit RGB pixels (row-major) as a PNG with the fixed settings.
pub(crate) fn encode_rgb(pixels: &[u8], width: usize, height: usize) -> Result<Vec<u8>> {
    encode_raw(pixels, width, height, ExtendedColorType::Rgb8)
}

/// Writes 8-bit RGB pixels (row-major, `width` × `height`) as a PNG file through the atomic
/// writer (what the renderer and the command's figures write).
pub fn write_rgb(path: &Path, pixels: &[u8], width: usize, height: usize) -> Result<()> {
    write_bytes(path, &encode_rgb(pixels, width, height)?)
}

fn encode_raw(pixels: &[u8], width: usize, height: usize, colour: ExtendedColorType) -> Result<Vec<u8>> {
    let (w, h) = (u32::try_from(width), u32::try_from(height));
    let (Ok(w), Ok(h)) = (w, h) else {
        return Err(Error::Invalid(format!("a {width}x{height} image is too large for PNG")));
    };
    let mut out = Vec::new();
    PngEncoder::new_with_quality(&mut out, CompressionType::Best, FilterType::Adaptive)
        .write_image(pixels, w, h, colour)
        .map_err(|e| Error::Invalid(format!("cannot encode a {width}x{height} PNG: {e}")))?;
    Ok(out)
}

/// Writes `grid` to `path` as an 8-bit greyscale PNG (temporary file + rename).
///
/// ```
/// # let dir = tempfile::tempdir().unwrap();
/// use lfdnav_core::OccupancyGrid;
/// use lfdnav_core::io::png::{read_png, write_png};
/// let g = OccupancyGrid::new(53, 53);
/// let p = dir.path().join("empty.png");
/// write_png(&p, &g).unwrap();
/// assert_eq!(read_png(&p).unwrap(), g);
/// ```
pub fn write_png(path: impl AsRef<Path>, grid: &OccupancyGrid) -> Result<()> {
    let path = path.as_ref();
    let bytes = encode_png(grid)?;
    write_bytes(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Cell;
    use proptest::prelude::*;

    fn sample() -> OccupancyGrid {
        let mut g = OccupancyGrid::new(7, 3);
        g.fill_rect(1, 0, 2, 1, true);
        g.set_blocked(Cell::new(6, 2), true).unwrap();
        g
    }

    #[test]
    fn colour_images_are_converted_to_luma() {
        // Dark red (luma ~ 54) is an obstacle, light yellow (luma ~ 245) free, mid grey 128 free.
        let img =
            image::RgbaImage::from_raw(3, 1, vec![150, 0, 0, 255, 255, 250, 180, 0, 128, 128, 128, 255])
                .unwrap();
        let mut bytes = std::io::Cursor::new(Vec::new());
        img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        let g = parse_png(bytes.get_ref(), "c.png").unwrap();
        assert_eq!(g.cells(), &[true, false, false]);
    }

    #[test]
    fn sixteen_bit_grey_is_read() {
        let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(2, 1, vec![1000u16, 60000]).unwrap();
        let mut bytes = std::io::Cursor::new(Vec::new());
        img.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
        assert_eq!(parse_png(bytes.get_ref(), "d.png").unwrap().cells(), &[true, false]);
    }

    #[test]
    fn writer_is_8_bit_grey_black_and_white() {
        let bytes = encode_png(&sample()).unwrap();
        let img = image::load_from_memory(&bytes).unwrap();
        assert_eq!(img.color(), image::ColorType::L8);
        let raw = img.to_luma8().into_raw();
        assert!(raw.iter().all(|&v| v == 0 || v == 255));
        assert_eq!(raw[1], 0);
        assert_eq!(raw[0], 255);
    }

    #[test]
    fn writer_is_deterministic() {
        assert_eq!(encode_png(&sample()).unwrap(), encode_png(&sample()).unwrap());
    }

    #[test]
    fn truncated_and_corrupt_files_name_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("cut.png");
        let bytes = encode_png(&OccupancyGrid::new(53, 53)).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() - 20]).unwrap();
        let msg = read_png(&p).unwrap_err().to_string();
        assert!(msg.contains("cut.png") && msg.contains("cannot decode"), "{msg}");
        std::fs::write(&p, b"not a png at all").unwrap();
        let msg = read_png(&p).unwrap_err().to_string();
        assert!(msg.contains("cut.png"), "{msg}");
        let msg = read_png(dir.path().join("missing.png")).unwrap_err().to_string();
        assert!(msg.contains("missing.png"), "{msg}");
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        #[test]
        fn png_round_trip((w, h, cells) in (1usize..20, 1usize..20)
            .prop_flat_map(|(w, h)| (Just(w), Just(h), proptest::collection::vec(any::<bool>(), w * h))))
        {
            let g = OccupancyGrid::from_cells(w, h, cells).unwrap();
            let back = parse_png(&encode_png(&g).unwrap(), "p.png").unwrap();
            prop_assert_eq!(back, g);
        }
    }
}
