//! `modal gen SHAPE [--PARAM VALUE …] -o OUT`: write one of the `mesh_core::generate` meshes.
//!
//! Each shape is a clap subcommand whose flags are the fields of its parameter struct in
//! kebab-case, each defaulting to the library's `Params::default()`. The output format follows
//! the extension of `-o`; exact vertex normals are written when the generator has them and the
//! format can store them (PLY, glTF); tetrahedral shapes written to a surface format become their
//! boundary surface.

mod values;

use crate::error::Result;
use clap::Command;
use mesh_core::VertexAttributes;
use mesh_core::generate::{self, Generated, GeneratedTet};
use mesh_core::io::{self, AnyMesh, Format, WriteOptions};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use values::Flag;

/// Arguments of `modal gen`.
#[derive(Debug, clap::Args)]
pub struct GenArgs {
    /// The shape to generate.
    #[command(subcommand)]
    pub shape: Shape,
}

/// The output file, common to every shape.
#[derive(Debug, Clone, clap::Args)]
pub struct OutputArg {
    /// Output file; its extension chooses the format (written atomically).
    #[arg(short = 'o', long = "output", value_name = "OUT")]
    pub path: PathBuf,
}

/// Declares one argument struct per shape: a flag per parameter field, defaulting to
/// `Params::default()`, plus `-o OUT`; `params()` turns the flags back into the struct. The
/// struct literal lists every field, so a field added to a parameter struct fails to compile
/// here until it gets its flag.
macro_rules! shape_args {
    ($(
        $(#[$doc:meta])*
        $name:ident for $params:path {
            $( $(#[$fdoc:meta])* $field:ident: $ty:ty ),* $(,)?
        }
    )*) => {$(
        $(#[$doc])*
        #[derive(Debug, Clone, clap::Args)]
        pub struct $name {
            $(
                $(#[$fdoc])*
                #[arg(
                    long,
                    allow_negative_numbers = true,
                    default_value_t = Flag::to_cli(<$params>::default().$field)
                )]
                pub $field: <$ty as Flag>::Cli,
            )*
            #[command(flatten)]
            #[allow(missing_docs)]
            pub output: OutputArg,
        }

        impl $name {
            /// The generator parameters given by the flags.
            pub fn params(&self) -> $params {
                $params { $($field: <$ty as Flag>::from_cli(self.$field.clone()),)* }
            }
        }
    )*};
}

shape_args! {
    /// Parameters of `modal gen plate`.
    PlateArgs for generate::PlateParams {
        /// Cells per side (the plate has (n+1)² vertices).
        n: usize,
        /// Side length.
        size: f64,
        /// Random displacement of interior vertices, as a fraction of the cell size.
        jitter: f64,
        /// Seed of the jitter's random generator.
        seed: u64,
    }

    /// Parameters of `modal gen bent-plate`.
    BentPlateArgs for generate::BentPlateParams {
        /// Cells per side.
        n: usize,
        /// Side length.
        size: f64,
        /// Fold angle in degrees (0 is flat).
        angle_deg: f64,
        /// Grid line to fold along (`auto`: the middle one).
        fold_index: Option<usize>,
        /// Radius of the rounded fold (0: a sharp fold along mesh edges).
        fillet_radius: f64,
        /// Segments across a rounded fold.
        fillet_segments: usize,
    }

    /// Parameters of `modal gen icosphere`.
    IcosphereArgs for generate::IcosphereParams {
        /// Loop subdivisions of the icosahedron (V = 10·4^s + 2).
        subdivisions: usize,
        /// Sphere radius.
        radius: f64,
    }

    /// Parameters of `modal gen uv-sphere`.
    UvSphereArgs for generate::UvSphereParams {
        /// Rings of latitude.
        n_lat: usize,
        /// Meridians.
        n_lon: usize,
        /// Sphere radius.
        radius: f64,
    }

    /// Parameters of `modal gen torus`.
    TorusArgs for generate::TorusParams {
        /// Distance from the centre to the tube's centre line.
        major_radius: f64,
        /// Radius of the tube.
        minor_radius: f64,
        /// Segments around the centre line.
        nu: usize,
        /// Segments around the tube.
        nv: usize,
    }

    /// Parameters of `modal gen enneper`.
    EnneperArgs for generate::EnneperParams {
        /// Radius of the Weierstrass disk |w| < r.
        r: f64,
        /// Power n of the generalised Enneper surface g = wⁿ.
        n_power: usize,
        /// Rings in the radial direction.
        nr: usize,
        /// Segments around.
        ntheta: usize,
    }

    /// Parameters of `modal gen trinoid`.
    TrinoidArgs for generate::TrinoidParams {
        /// Geodesic radius of the caps removed around the three ends.
        rho: f64,
        /// Subdivisions of the underlying sphere mesh.
        subdivisions: usize,
    }

    /// Parameters of `modal gen rounded-box`.
    RoundedBoxArgs for generate::RoundedBoxParams {
        /// Box size x,y,z.
        size: [f64; 3],
        /// Radius of the rounded edges and corners.
        radius: f64,
        /// Segments across each rounded edge.
        segments: usize,
        /// Cells along the shortest flat side.
        resolution: usize,
    }

    /// Parameters of `modal gen block`.
    BlockArgs for generate::BlockParams {
        /// Block size x,y,z.
        size: [f64; 3],
        /// Cells along x,y,z.
        n: [usize; 3],
    }

    /// Parameters of `modal gen tet-box`.
    TetBoxArgs for generate::TetBoxParams {
        /// Box size x,y,z.
        size: [f64; 3],
        /// Cells along x,y,z (each cell is split into tetrahedra).
        n: [usize; 3],
    }

    /// Parameters of `modal gen tet-bar`.
    TetBarArgs for generate::TetBarParams {
        /// Length along x.
        length: f64,
        /// Width along y.
        width: f64,
        /// Height along z.
        height: f64,
        /// Cells along the length.
        n_length: usize,
        /// Cells along the width.
        n_width: usize,
        /// Cells along the height.
        n_height: usize,
    }
}

/// Parameters of `modal gen catenoid` (written out by hand for the `--a` shorthand).
#[derive(Debug, Clone, clap::Args)]
pub struct CatenoidArgs {
    /// Symmetric piece |u| < A: shorthand for `--u-min -A --u-max A`.
    #[arg(long, value_name = "A", allow_negative_numbers = true, conflicts_with_all = ["u_min", "u_max"])]
    pub a: Option<f64>,
    /// Lower end of the height parameter u.
    #[arg(long, allow_negative_numbers = true, default_value_t = generate::CatenoidParams::default().u_min)]
    pub u_min: f64,
    /// Upper end of the height parameter u.
    #[arg(long, allow_negative_numbers = true, default_value_t = generate::CatenoidParams::default().u_max)]
    pub u_max: f64,
    /// Segments along u.
    #[arg(long, default_value_t = generate::CatenoidParams::default().nu)]
    pub nu: usize,
    /// Segments around (v).
    #[arg(long, default_value_t = generate::CatenoidParams::default().nv)]
    pub nv: usize,
    #[command(flatten)]
    #[allow(missing_docs)]
    pub output: OutputArg,
}

impl CatenoidArgs {
    /// The generator parameters given by the flags.
    pub fn params(&self) -> generate::CatenoidParams {
        let (u_min, u_max) = match self.a {
            Some(a) => (-a, a),
            None => (self.u_min, self.u_max),
        };
        generate::CatenoidParams { u_min, u_max, nu: self.nu, nv: self.nv }
    }
}

/// The shapes of `modal gen`.
#[derive(Debug, clap::Subcommand)]
pub enum Shape {
    /// Flat square plate of n×n cells split into triangles (a disk: χ = 1).
    Plate(PlateArgs),
    /// The plate folded along a grid line, optionally with a rounded fold.
    BentPlate(BentPlateArgs),
    /// Subdivided icosahedron projected to the sphere (χ = 2).
    Icosphere(IcosphereArgs),
    /// Latitude–longitude sphere with poles (χ = 2).
    UvSphere(UvSphereArgs),
    /// Torus of revolution (χ = 0, genus 1).
    Torus(TorusArgs),
    /// Catenoid piece x = (cosh u cos v, cosh u sin v, u), u_min < u < u_max (an annulus).
    Catenoid(CatenoidArgs),
    /// Exactly discrete-minimal catenoid of Polthier–Rossman (k-fold rings).
    DiscreteCatenoid(DiscreteCatenoidArgs),
    /// Enneper surface over the Weierstrass disk |w| < r (a disk).
    Enneper(EnneperArgs),
    /// Jorge–Meeks trinoid with caps of radius rho removed around its three ends.
    Trinoid(TrinoidArgs),
    /// Closed box with rounded edges and corners.
    RoundedBox(RoundedBoxArgs),
    /// Closed box surface of n_x×n_y×n_z cells.
    Block(BlockArgs),
    /// Tetrahedral box.
    TetBox(TetBoxArgs),
    /// Tetrahedral bar (a cantilever when clamped at x = 0).
    TetBar(TetBarArgs),
    /// Tetrahedral dumbbell: two blocks joined by a thinner bar.
    TetDumbbell(TetDumbbellArgs),
}

/// Run `modal gen`.
pub fn run(args: &GenArgs) -> Result<()> {
    use Shape as S;
    match &args.shape {
        S::Plate(a) => write_tri(&a.output.path, generate::plate(&a.params())?),
        S::BentPlate(a) => write_tri(&a.output.path, generate::bent_plate(&a.params())?),
        S::Icosphere(a) => write_tri(&a.output.path, generate::icosphere(&a.params())?),
        S::UvSphere(a) => write_tri(&a.output.path, generate::uv_sphere(&a.params())?),
        S::Torus(a) => write_tri(&a.output.path, generate::torus(&a.params())?),
        S::Catenoid(a) => write_tri(&a.output.path, generate::catenoid(&a.params())?),
        S::DiscreteCatenoid(a) => {
            write_tri(&a.output.path, generate::discrete_catenoid(&a.params())?)
        }
        S::Enneper(a) => write_tri(&a.output.path, generate::enneper(&a.params())?),
        S::Trinoid(a) => write_tri(&a.output.path, generate::trinoid(&a.params())?),
        S::RoundedBox(a) => write_tri(&a.output.path, generate::rounded_box(&a.params())?),
        S::Block(a) => write_tri(&a.output.path, generate::block(&a.params())?),
        S::TetBox(a) => write_tet(&a.output.path, generate::tet_box(&a.params())?),
        S::TetBar(a) => write_tet(&a.output.path, generate::tet_bar(&a.params())?),
        S::TetDumbbell(a) => write_tet(&a.output.path, generate::tet_dumbbell(&a.params())?),
    }
}

/// Write a generated surface, with its exact normals when the format can store them.
fn write_tri(path: &Path, generated: Generated) -> Result<()> {
    let format = Format::from_path(path)?;
    let mut attributes = VertexAttributes::default();
    if format_stores_normals(format) {
        attributes.normals = generated.normals;
    }
    io::write(path, &AnyMesh::Tri(generated.mesh), &attributes, &WriteOptions::default())?;
    Ok(())
}

/// Write a generated tetrahedral mesh (its boundary surface for a surface format).
fn write_tet(path: &Path, generated: GeneratedTet) -> Result<()> {
    let attributes = VertexAttributes::default();
    io::write(path, &AnyMesh::Tet(generated.mesh), &attributes, &WriteOptions::default())?;
    Ok(())
}

/// The formats that carry vertex normals.
fn format_stores_normals(format: Format) -> bool {
    matches!(format, Format::Ply | Format::Gltf | Format::Glb)
}

/// Add to `modal gen` a long-help section listing every shape with its parameters and their
/// defaults, built from the shape subcommands themselves so it cannot go stale.
pub fn with_shape_reference(gen: Command) -> Command {
    let mut text = String::from("Shapes and their parameters (every shape also takes -o OUT):\n");
    for shape in gen.get_subcommands() {
        let about = shape.get_about().map(|a| a.to_string()).unwrap_or_default();
        let _ = write!(text, "\n  {}  {}\n", shape.get_name(), about);
        for arg in shape.get_arguments() {
            let Some(long) = arg.get_long() else { continue };
            if long == "output" || long == "help" {
                continue;
            }
            let help = arg.get_help().map(|h| h.to_string()).unwrap_or_default();
            let default: Vec<String> =
                arg.get_default_values().iter().map(|v| v.to_string_lossy().into_owned()).collect();
            let default =
                if default.is_empty() { String::new() } else { format!(" [default: {}]", default.join(",")) };
            let _ = writeln!(text, "      --{long:<16} {help}{default}");
        }
    }
    gen.after_long_help(text).after_help("Run `modal gen --help` for every shape's parameters.")
}
