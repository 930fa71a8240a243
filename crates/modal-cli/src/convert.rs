//! `modal convert IN OUT [--ply-encoding …] [--msh-version …]`: read a mesh file and write it in
//! another format.

use crate::error::Result;
use mesh_core::io::{self, MshVersion, PlyEncoding, WriteOptions};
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
    /// Version of a Gmsh `.msh` output file (always ASCII).
    #[arg(long, value_enum, default_value_t = Msh::V22)]
    pub msh_version: Msh,
    /// Repair the input first (drop degenerate, duplicate and invalid elements, merge coincident
    /// vertices, remove unreferenced ones) and print one summary line on stderr.
    #[arg(long)]
    pub repair: bool,
}

/// `--msh-version` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Msh {
    /// Version 2.2, the most widely read.
    #[value(name = "2.2")]
    V22,
    /// Version 4.1, the current Gmsh format.
    #[value(name = "4.1")]
    V41,
}

impl From<Msh> for MshVersion {
    fn from(v: Msh) -> Self {
        match v {
            Msh::V22 => MshVersion::V22,
            Msh::V41 => MshVersion::V41,
        }
    }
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
    let (file, repaired) = crate::load::read(&args.input, args.repair)?;
    let options = WriteOptions {
        ply_encoding: args.ply_encoding.into(),
        msh_version: args.msh_version.into(),
    };
    io::write(&args.output, &file.mesh, &file.attributes, &options)?;
    if let Some(r) = repaired {
        eprintln!("{}", r.line(&args.input));
    }
    Ok(())
}
