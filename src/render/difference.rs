//! Two images compared as people see them, by NVIDIA's FLIP (nv-flip): a per-pixel error from
//! 0 (identical) to 1, weighing colour and edge differences by what the eye resolves at the
//! default viewing distance. A figure's regression is decided by a high percentile, not the
//! mean: a tilted axis changes a few thousand of two million pixels, which moves the mean by
//! about 1e-3, while the 99.9th percentile goes from 0 to the size of the change.

use std::path::Path;

use crate::io::lines::{MAX_FILE_BYTES, Shape, read_shaped};

use super::RenderError;

/// The FLIP error of one image against another.
#[derive(Debug, Clone, PartialEq)]
pub struct ImageDifference {
    pub width: u32,
    pub height: u32,
    pub mean: f64,
    /// The percentile asked for, and the error that many of the pixels stay at or below.
    pub percentile: f64,
    pub at_percentile: f64,
    pub max: f64,
    /// Pixels whose error is above [`NOTICEABLE`].
    pub noticeable_pixels: usize,
    /// The error of every pixel, row by row.
    pub errors: Vec<f32>,
}

/// A FLIP error that people notice at a glance.
pub const NOTICEABLE: f32 = 0.1;

/// Reads a PNG (or any format the `image` crate reads with its enabled features, told from
/// its first bytes) as RGB: once, through the bounded reader, so that a pipe or `-` works.
pub fn read_rgb(path: &Path) -> Result<image::RgbImage, RenderError> {
    let bytes = read_shaped(path, "image", MAX_FILE_BYTES, |_| Ok(Shape::Binary))?;
    image::load_from_memory(&bytes)
        .map(|image| image.to_rgb8())
        .map_err(|e| RenderError::Image {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
}

/// The FLIP error of `test` against `reference` (same size), with the `percentile` (0 to 100)
/// of the per-pixel errors.
pub fn difference(
    reference: &image::RgbImage,
    test: &image::RgbImage,
    percentile: f64,
) -> Result<ImageDifference, RenderError> {
    if reference.dimensions() != test.dimensions() {
        return Err(RenderError::SizeMismatch {
            reference: reference.dimensions(),
            test: test.dimensions(),
        });
    }
    let (width, height) = reference.dimensions();
    let map = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(width, height, reference.as_raw()),
        nv_flip::FlipImageRgb8::with_data(width, height, test.as_raw()),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let errors = map.to_vec();
    let mut sorted = errors.clone();
    sorted.sort_by(f32::total_cmp);
    let n = sorted.len();
    let rank = ((percentile / 100.0 * n as f64).ceil() as usize).clamp(1, n);
    Ok(ImageDifference {
        width,
        height,
        mean: errors.iter().map(|&e| f64::from(e)).sum::<f64>() / n as f64,
        percentile,
        at_percentile: f64::from(sorted[rank - 1]),
        max: f64::from(sorted[n - 1]),
        noticeable_pixels: errors.iter().filter(|&&e| e > NOTICEABLE).count(),
        errors,
    })
}

impl ImageDifference {
    /// The error map in FLIP's magma colours (black: identical; yellow: most different), as
    /// PNG bytes.
    pub fn diff_png(&self) -> Result<Vec<u8>, RenderError> {
        let map = nv_flip::FlipImageFloat::with_data(self.width, self.height, &self.errors);
        let coloured = map.apply_color_lut(&nv_flip::magma_lut());
        let image = image::RgbImage::from_raw(self.width, self.height, coloured.to_vec()).ok_or(
            RenderError::Encode {
                message: "the diff buffer has the wrong size".to_string(),
            },
        )?;
        super::targets::encode_png(&image)
    }

    /// One line for people: mean, percentile, max, and how many pixels changed noticeably.
    pub fn summary(&self) -> String {
        format!(
            "FLIP mean {:.5}, {}th percentile {:.4}, max {:.4}; {} of {} pixels above {NOTICEABLE}",
            self.mean,
            self.percentile,
            self.at_percentile,
            self.max,
            self.noticeable_pixels,
            self.errors.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grey(width: u32, height: u32, value: u8) -> image::RgbImage {
        image::RgbImage::from_pixel(width, height, image::Rgb([value; 3]))
    }

    #[test]
    fn identical_images_differ_by_nothing_and_a_spot_shows_where_it_is() {
        let reference = grey(64, 48, 90);
        let same = difference(&reference, &reference, 99.9).expect("same size");
        assert_eq!((same.mean, same.at_percentile, same.max), (0.0, 0.0, 0.0));
        // A white 4 x 4 spot at (40, 10): 16 of 3072 pixels, about 0.5%.
        let mut spotted = reference.clone();
        for y in 10..14 {
            for x in 40..44 {
                spotted.put_pixel(x, y, image::Rgb([255; 3]));
            }
        }
        let d = difference(&reference, &spotted, 99.9).expect("same size");
        assert!(d.at_percentile > 0.3, "{}", d.summary());
        assert!(d.mean < 0.02, "{}", d.summary());
        // The 50th percentile is untouched, and the errors sit on the spot.
        assert_eq!(
            difference(&reference, &spotted, 50.0)
                .expect("ok")
                .at_percentile,
            0.0
        );
        let worst = d
            .errors
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, _)| (i as u32 % 64, i as u32 / 64))
            .expect("pixels");
        assert!(
            (39..=44).contains(&worst.0) && (9..=14).contains(&worst.1),
            "{worst:?}"
        );
        assert_eq!(
            difference(&reference, &grey(64, 47, 90), 99.9),
            Err(RenderError::SizeMismatch {
                reference: (64, 48),
                test: (64, 47)
            })
        );
        let png = d.diff_png().expect("encodes");
        assert_eq!(&png[1..4], b"PNG");
    }
}
