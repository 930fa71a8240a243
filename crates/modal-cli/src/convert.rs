//! `modal convert IN OUT [--ply-encoding …]`: read a mesh file and write it in another format.

use crate::error::Result;
use mesh_core::io::{self, PlyEncoding, WriteOptions};
use std::path::PathBuf;

/// Arguments of `modal convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// The input mesh file (format chosen by its extension).
    pub input: PathBuf,
    /// The output file (format chosen by its extension; written atomically).
    pub output: PathBuf,
    /// Encoding of a PLY output file.
    #[arg(long, value_enum, default_value_t = Encoding::BinaryLe)]
    pub ply_encoding: Encoding,
}

/// `--ply-encoding` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Encoding {
    /// Text.
    Ascii,
    /// Binary, little-endian.
    BinaryLe,
    /// Binary, big-endian.
    BinaryBe,
}

impl From<Encoding> for PlyEncoding {
    fn from(e: Encoding) -> Self {
        match e {
            Encoding::Ascii => PlyEncoding::Ascii,
            Encoding::BinaryLe => PlyEncoding::BinaryLittleEndian,
            Encoding::BinaryBe => PlyEncoding::BinaryBigEndian,
        }
    }
}

/// Run `modal convert`. Vertex attributes (normals, colours, scalars) are carried over where
/// the output format can hold them; a tetrahedral mesh written to a surface format becomes its
/// boundary surface.
pub fn run(args: &ConvertArgs) -> Result<()> {
    let file = io::read(&args.input)?;
    let options = WriteOptions { ply_encoding: args.ply_encoding.into(), ..WriteOptions::default() };
    io::write(&args.output, &file.mesh, &file.attributes, &options)?;
    Ok(())
}
