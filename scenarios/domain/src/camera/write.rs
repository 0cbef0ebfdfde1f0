//! Depth images to files a user can open: 16-bit PGM (any image viewer; depth in tenths of a
//! millimetre) and NumPy `.npy` (exact f32 metres, `numpy.load`).

use std::io::Write;
use std::path::Path;

use super::DepthImage;

/// PGM depth unit [m]: 0.1 mm, so 16 bits reach 6.55 m
pub const PGM_DEPTH_UNIT: f32 = 0.0001;

impl DepthImage {
    /// The image as a binary 16-bit PGM (P5, big-endian, maxval 65535): each pixel the depth
    /// in units of `PGM_DEPTH_UNIT` (0.1 mm), 0 for no return.
    pub fn to_pgm(&self) -> Vec<u8> {
        let mut out = format!("P5\n# depth in units of 0.1 mm; 0 = no return\n{} {}\n65535\n", self.width(), self.height()).into_bytes();
        out.reserve(2 * self.depth.len());
        for &d in &self.depth {
            let v = (d / PGM_DEPTH_UNIT).round().clamp(0.0, 65535.0) as u16;
            out.extend_from_slice(&v.to_be_bytes());
        }
        out
    }

    /// The image as a NumPy `.npy` file (format 1.0): little-endian f32, shape (height, width),
    /// C order, metres.
    pub fn to_npy(&self) -> Vec<u8> {
        let dict = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({}, {}), }}", self.height(), self.width());
        // magic (6) + version (2) + header length (2) + dict, padded with spaces and a newline
        // to a multiple of 64 bytes
        let unpadded = 10 + dict.len() + 1;
        let padding = (64 - unpadded % 64) % 64;
        let header = format!("{dict}{}\n", " ".repeat(padding));
        let mut out = Vec::with_capacity(10 + header.len() + 4 * self.depth.len());
        out.extend_from_slice(b"\x93NUMPY\x01\x00");
        out.extend_from_slice(&(header.len() as u16).to_le_bytes());
        out.extend_from_slice(header.as_bytes());
        for &d in &self.depth {
            out.extend_from_slice(&d.to_le_bytes());
        }
        out
    }

    pub fn write_pgm(&self, path: impl AsRef<Path>) -> std::io::Result<()> {
        std::fs::File::create(path)?.write_all(&self.to_pgm())
    }

    pub fn write_npy(&self, path: impl AsRef<Path>) -> std::io::Result<()> {
        std::fs::File::create(path)?.write_all(&self.to_npy())
    }
}
