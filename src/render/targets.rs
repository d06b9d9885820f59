//! Where offscreen frames go: multisampled colour and depth, a resolved texture, and the
//! buffer the pixels are read back through. Also the image that comes back.

use super::{RenderError, SAMPLES};

/// Offscreen images are sRGB RGBA, saved as they come back.
pub const COLOUR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
/// Depth with a stencil: the ghost's colour pass marks each sample it blends, so that two of
/// its surfaces at one depth (a cylinder's cap in a box's face) blend there once.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24PlusStencil8;

/// An RGBA8 image, sRGB, rows top to bottom.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Image {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        [
            self.rgba[i],
            self.rgba[i + 1],
            self.rgba[i + 2],
            self.rgba[i + 3],
        ]
    }

    /// The image as PNG bytes.
    pub fn to_png(&self) -> Result<Vec<u8>, RenderError> {
        let image = image::RgbaImage::from_raw(self.width, self.height, self.rgba.clone()).ok_or(
            RenderError::Encode {
                message: "the image buffer has the wrong size".to_string(),
            },
        )?;
        encode_png(&image)
    }
}

/// The textures and readback buffer of one image size, kept between frames of that size.
pub(super) struct Targets {
    pub width: u32,
    pub height: u32,
    pub resolved: wgpu::Texture,
    pub msaa_view: wgpu::TextureView,
    pub resolved_view: wgpu::TextureView,
    pub depth_view: wgpu::TextureView,
    pub readback: wgpu::Buffer,
}

impl Targets {
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let resolved = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("resolved colour"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: COLOUR_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let (msaa_view, depth_view) = frame_views(device, COLOUR_FORMAT, width, height, SAMPLES);
        let msaa_view = msaa_view.expect("4 samples have a multisampled colour");
        Targets {
            width,
            height,
            msaa_view,
            resolved_view: resolved.create_view(&Default::default()),
            depth_view,
            resolved,
            readback: readback_buffer(device, width, height),
        }
    }
}

/// GPU memory a pixel of an offscreen frame takes: RGBA8 colour and 32-bit depth at
/// [`super::SAMPLES`] samples each, the resolved image and its readback.
pub const BYTES_PER_PIXEL: u64 = 4 * super::SAMPLES as u64 * 2 + 4 + 4;

/// A buffer to copy a `width` x `height` RGBA8 frame into and map.
pub fn readback_buffer(device: &wgpu::Device, width: u32, height: u32) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: (padded_row(width) * height) as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    })
}

/// Bytes per row of a readback of `width` RGBA8 pixels, padded to the copy alignment.
pub fn padded_row(width: u32) -> u32 {
    (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

/// The colour and depth textures of a frame of `samples` per pixel: with several, the
/// multisampled colour to resolve from; with one there is none (the frame is drawn straight
/// into its final texture), only the depth.
pub fn frame_views(
    device: &wgpu::Device,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
    samples: u32,
) -> (Option<wgpu::TextureView>, wgpu::TextureView) {
    let target = |label, format| {
        device
            .create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width,
                    height,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                view_formats: &[],
            })
            .create_view(&Default::default())
    };
    (
        (samples > 1).then(|| target("msaa colour", format)),
        target("depth", DEPTH_FORMAT),
    )
}

/// Records a copy of the top-left `width` x `height` of `texture` (RGBA8 or BGRA8; the whole
/// of it, or the part a window's figure is drawn in) into `readback` (rows
/// `padded_row(width)` bytes apart), to be read by [`map_readback`] once submitted: what is
/// recorded after it in the same encoder (the viewer's panels) is not in the copy.
pub fn copy_to_readback(
    encoder: &mut wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    readback: &wgpu::Buffer,
    (width, height): (u32, u32),
) {
    encoder.copy_texture_to_buffer(
        wgpu::TexelCopyTextureInfo {
            texture,
            mip_level: 0,
            origin: wgpu::Origin3d::ZERO,
            aspect: wgpu::TextureAspect::All,
        },
        wgpu::TexelCopyBufferInfo {
            buffer: readback,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded_row(width)),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
}

/// Submits `encoder` with a copy of `texture` into `readback` and returns the pixels as RGBA.
pub fn read_back(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    mut encoder: wgpu::CommandEncoder,
    texture: &wgpu::Texture,
    readback: &wgpu::Buffer,
) -> Result<Image, RenderError> {
    let size = (texture.width(), texture.height());
    copy_to_readback(&mut encoder, texture, readback, size);
    queue.submit([encoder.finish()]);
    map_readback(device, texture, readback, size)
}

/// Waits for the submitted copy of `width` x `height` of `texture` in `readback` and returns
/// its pixels as RGBA.
pub fn map_readback(
    device: &wgpu::Device,
    texture: &wgpu::Texture,
    readback: &wgpu::Buffer,
    (width, height): (u32, u32),
) -> Result<Image, RenderError> {
    let padded = padded_row(width);
    let bgra = matches!(
        texture.format(),
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    let slice = readback.slice(..);
    slice.map_async(wgpu::MapMode::Read, |_| {});
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(|e| RenderError::Frame {
            message: format!("the GPU did not finish the frame: {e}"),
        })?;
    let mapped = slice.get_mapped_range().map_err(|e| RenderError::Frame {
        message: format!("cannot read the frame back: {e}"),
    })?;
    let row = (width * 4) as usize;
    let mut rgba = Vec::with_capacity(row * height as usize);
    for y in 0..height {
        let start = (y * padded) as usize;
        rgba.extend_from_slice(&mapped[start..start + row]);
    }
    drop(mapped);
    readback.unmap();
    if bgra {
        for pixel in rgba.chunks_exact_mut(4) {
            pixel.swap(0, 2);
        }
    }
    Ok(Image {
        width,
        height,
        rgba,
    })
}

/// Any RGB or RGBA image as PNG bytes.
pub(crate) fn encode_png<P>(image: &image::ImageBuffer<P, Vec<u8>>) -> Result<Vec<u8>, RenderError>
where
    P: image::PixelWithColorType<Subpixel = u8>,
{
    let mut png = std::io::Cursor::new(Vec::new());
    image
        .write_to(&mut png, image::ImageFormat::Png)
        .map_err(|e| RenderError::Encode {
            message: e.to_string(),
        })?;
    Ok(png.into_inner())
}
