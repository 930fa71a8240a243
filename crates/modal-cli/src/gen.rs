//! `modal gen SHAPE [--PARAM VALUE …] -o OUT`: write one of the `mesh_core::generate` meshes.
//!
//! Each shape is a clap subcommand whose flags are the fields of its parameter struct in
//! kebab-case, each defaulting to the library's `Params::default()`. The output format follows
//! the extension of `-o`; exact vertex normals are written when the generator has them and the
//! format can store them (OBJ, PLY, OFF, glTF); tetrahedral shapes written to a surface format
//! become their boundary surface.

mod values;

use crate::error::Result;
use clap::Command;
use mesh_core::VertexAttributes;
use mesh_core::generate::{self, Generated, GeneratedTet};
use mesh_core::io::{self, AnyMesh, WriteOptions};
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
        /// Cells per side: (n+1)² vertices, 2n² triangles, spacing h = size/n.
        n: usize,
        /// Side length of the square [0, size]².
        size: f64,
        /// In-plane random displacement of interior vertices, a fraction of h in [0, 0.5).
        jitter: f64,
        /// Seed of the jitter's random generator.
        seed: u64,
    }

    /// Parameters of `modal gen bent-plate`.
    BentPlateArgs for generate::BentPlateParams {
        /// Cells per side of the flat plate.
        n: usize,
        /// Side length of the flat square.
        size: f64,
        /// Fold angle in degrees, in (−180, 180): the angle between the two parts' normals.
        angle_deg: f64,
        /// Fold line x = fold_index·h, in 1..=n−1 (`auto`: n/2).
        fold_index: Option<usize>,
        /// Radius of the rounded fold (0: a sharp crease along mesh edges, an exact isometry).
        fillet_radius: f64,
        /// Mesh columns on a rounded fold (ignored for a sharp one).
        fillet_segments: usize,
    }

    /// Parameters of `modal gen icosphere`.
    IcosphereArgs for generate::IcosphereParams {
        /// Midpoint subdivisions of the icosahedron, 0..=9 (V = 10·4^s + 2).
        subdivisions: usize,
        /// Sphere radius.
        radius: f64,
    }

    /// Parameters of `modal gen uv-sphere`.
    UvSphereArgs for generate::UvSphereParams {
        /// Latitude bands from pole to pole (V = (n_lat − 1)·n_lon + 2).
        n_lat: usize,
        /// Meridians.
        n_lon: usize,
        /// Sphere radius.
        radius: f64,
    }

    /// Parameters of `modal gen spherical-cap`.
    SphericalCapArgs for generate::SphericalCapParams {
        /// Polar radius θ₀ of the cap in radians, 0 < θ₀ < π (π/2: the hemisphere).
        theta: f64,
        /// Rings from the pole to the boundary circle.
        nr: usize,
        /// Sphere radius.
        radius: f64,
    }

    /// Parameters of `modal gen torus`.
    TorusArgs for generate::TorusParams {
        /// Distance R from the axis to the centre of the tube.
        major_radius: f64,
        /// Tube radius r, 0 < r < R.
        minor_radius: f64,
        /// Segments around the big circle (V = nu·nv).
        nu: usize,
        /// Segments around the tube.
        nv: usize,
    }

    /// Parameters of `modal gen enneper`.
    EnneperArgs for generate::EnneperParams {
        /// Radius of the Weierstrass disk |w| < r.
        r: f64,
        /// Exponent n of the Gauss map g = wⁿ (1: the classical surface).
        n_power: u32,
        /// Rings (radial segments).
        nr: usize,
        /// Vertices on the outer ring (at least 2·nr).
        ntheta: usize,
    }

    /// Parameters of `modal gen discrete-catenoid`.
    DiscreteCatenoidArgs for generate::DiscreteCatenoidParams {
        /// Vertices per ring (the symmetry order).
        k: usize,
        /// Number of rings.
        rings: usize,
        /// Waist parameter r.
        r: f64,
        /// Height step δ between consecutive rings.
        delta: f64,
    }

    /// Parameters of `modal gen trinoid`.
    TrinoidArgs for generate::TrinoidParams {
        /// Geodesic radius ρ of the caps removed around the three ends, in (0, π/3).
        rho: f64,
        /// Resolution level s, 0..=9: each cap circle carries 2^(s+2) vertices.
        subdivisions: usize,
    }

    /// Parameters of `modal gen rounded-box`.
    RoundedBoxArgs for generate::RoundedBoxParams {
        /// Bounding-box size x,y,z.
        size: [f64; 3],
        /// Fillet radius r, 0 ≤ r < min(size)/2 (0: a sharp box).
        radius: f64,
        /// Segments per fillet quarter-circle (even).
        segments: usize,
        /// Cells along the shortest flat side (the others get proportionally many).
        resolution: usize,
    }

    /// Parameters of `modal gen block`.
    BlockArgs for generate::BlockParams {
        /// Box size x,y,z (the box is [0, x]×[0, y]×[0, z]).
        size: [f64; 3],
        /// Cells along x,y,z of the grid on its faces.
        n: [usize; 3],
    }

    /// Parameters of `modal gen tet-box`.
    TetBoxArgs for generate::TetBoxParams {
        /// Box size x,y,z (the box is [0, x]×[0, y]×[0, z]).
        size: [f64; 3],
        /// Cells along x,y,z, each split into 6 tetrahedra (Kuhn).
        n: [usize; 3],
    }

    /// Parameters of `modal gen tet-bar`.
    TetBarArgs for generate::TetBarParams {
        /// Length along x (the bar is [0, length] × centred cross-section).
        length: f64,
        /// Extent along y.
        width: f64,
        /// Extent along z.
        height: f64,
        /// Cells along the length.
        n_length: usize,
        /// Cells along the width.
        n_width: usize,
        /// Cells along the height.
        n_height: usize,
    }

    /// Parameters of `modal gen tet-dumbbell`.
    TetDumbbellArgs for generate::TetDumbbellParams {
        /// Edge length c of each of the two cubes.
        cube_size: f64,
        /// Length of the bar between the cubes.
        bar_length: f64,
        /// Side b of the bar's square cross-section, 0 < b ≤ c.
        bar_width: f64,
        /// Cells along a cube edge (cell size h = c / resolution).
        resolution: usize,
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
    /// Segments along u (nu + 1 rings).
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
    /// Geodesic cap θ ≤ θ₀ of the sphere, a polar grid (a disk: χ = 1; the hemisphere by default).
    SphericalCap(SphericalCapArgs),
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
    /// Closed box with rounded edges and corners (exact normals; χ = 2).
    RoundedBox(RoundedBoxArgs),
    /// Closed surface of an axis-aligned box, a regular grid on each face (χ = 2).
    Block(BlockArgs),
    /// Tetrahedral box: n_x×n_y×n_z cells, 6 tetrahedra each.
    TetBox(TetBoxArgs),
    /// Tetrahedral bar along x (a cantilever when clamped at x = 0).
    TetBar(TetBarArgs),
    /// Tetrahedral dumbbell: two cubes joined by a thinner square bar.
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
        S::SphericalCap(a) => write_tri(&a.output.path, generate::spherical_cap(&a.params())?),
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

/// Write a generated surface with its exact normals, if it has them (`mesh_core::io` writes them
/// where the format can hold them: OBJ, PLY, OFF, glTF; TetGen and Gmsh drop them).
fn write_tri(path: &Path, generated: Generated) -> Result<()> {
    let attributes = VertexAttributes { normals: generated.normals, ..Default::default() };
    io::write(path, &AnyMesh::Tri(generated.mesh), &attributes, &WriteOptions::default())?;
    Ok(())
}

/// Write a generated tetrahedral mesh (its boundary surface for a surface format).
fn write_tet(path: &Path, generated: GeneratedTet) -> Result<()> {
    let attributes = VertexAttributes::default();
    io::write(path, &AnyMesh::Tet(generated.mesh), &attributes, &WriteOptions::default())?;
    Ok(())
}

/// Add to `modal gen` a long-help section listing every shape with its parameters and their
/// defaults, built from the shape subcommands themselves so it cannot go stale.
pub fn with_shape_reference(cmd: Command) -> Command {
    let mut text = String::from("Shapes and their parameters (every shape also takes -o OUT):\n");
    for shape in cmd.get_subcommands() {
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
            let default = if default.is_empty() {
                String::new()
            } else {
                format!(" [default: {}]", default.join(","))
            };
            let _ = writeln!(text, "      --{long:<16} {help}{default}");
        }
    }
    cmd.after_long_help(text).after_help("Run `modal gen --help` for every shape's parameters.")
}
