//! Images: a planar buffer type and the file formats camsim reads and writes.

pub mod display;
pub mod flo;
pub mod io;
pub mod kitti;
pub mod layers;

/// A planar image: `channels` named planes of `width * height` values each, row-major with
/// row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct Image<T> {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// Channel names (EXR convention: `R`, `G`, `B`, `layer.R`, ...).
    pub names: Vec<String>,
    /// One plane per channel.
    pub planes: Vec<Vec<T>>,
}

impl<T: Clone> Image<T> {
    /// An image with the given channel planes; every plane must hold `width * height` values.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            width,
            height,
            names: Vec::new(),
            planes: Vec::new(),
        }
    }

    /// Adds a channel plane (panics if its length is not `width * height`: a programming error).
    pub fn push_channel(&mut self, name: impl Into<String>, plane: Vec<T>) {
        assert_eq!(plane.len(), self.width as usize * self.height as usize, "plane size");
        self.names.push(name.into());
        self.planes.push(plane);
    }

    /// The plane named `name`.
    pub fn channel(&self, name: &str) -> Option<&[T]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.planes[i].as_slice())
    }
}
