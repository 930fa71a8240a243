//! The scene file's JSON schema, version 1 (`docs/cli.md`, "modal animate"). Every object
//! rejects unknown fields, so a typo is an error naming the field, not a silent default.

use serde::Deserialize;

/// The scene document.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    pub version: u32,
    pub mesh: Option<String>,
    pub model: ModelSpec,
    pub gravity: Option<[f64; 3]>,
    pub linearise_at: Option<LineariseSpec>,
    pub method: Option<String>,
    pub fixed: Option<OneOrMany<Selection>>,
    pub sliding: Option<OneOrMany<Selection>>,
    pub keyframes: Option<Vec<KeyframeSpec>>,
    pub pieces: Option<Vec<PieceSpec>>,
    pub space: Option<SpaceSpec>,
    pub damping: Option<DampingSpec>,
    pub stiffness_scale: Option<f64>,
}

/// The physical model and its parameters (defaults as in `modal vib`).
#[derive(Debug, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum ModelSpec {
    Shell {
        #[serde(default = "one")]
        bending: f64,
        #[serde(default = "hundred")]
        stretch: f64,
        #[serde(default = "one")]
        density: f64,
    },
    Stvk {
        #[serde(default = "thousand")]
        young: f64,
        #[serde(default = "poisson")]
        poisson: f64,
        #[serde(default = "one")]
        density: f64,
    },
    Rod {
        #[serde(default = "four_links")]
        links: usize,
        #[serde(default = "four")]
        length: f64,
        #[serde(default = "one")]
        mass: f64,
        #[serde(default = "one")]
        bending: f64,
        #[serde(default)]
        fix_root: bool,
    },
    Luxo {
        #[serde(default = "one")]
        density: f64,
        #[serde(default = "one")]
        bending: f64,
    },
}

fn one() -> f64 {
    1.0
}
fn four() -> f64 {
    4.0
}
fn hundred() -> f64 {
    100.0
}
fn thousand() -> f64 {
    1000.0
}
fn poisson() -> f64 {
    0.3
}
fn four_links() -> usize {
    4
}

/// One value or a list of them.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum OneOrMany<T> {
    One(T),
    Many(Vec<T>),
}

impl<T> OneOrMany<T> {
    pub fn as_slice(&self) -> &[T] {
        match self {
            OneOrMany::One(t) => std::slice::from_ref(t),
            OneOrMany::Many(v) => v,
        }
    }
}

/// A set of vertices: every vertex on a plane, or a list, or both.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Selection {
    pub plane: Option<String>,
    pub vertices: Option<Vec<usize>>,
}

/// Coordinates given inline (a list of numbers) or as a file.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum Coordinates {
    Inline(Vec<f64>),
    File(String),
}

/// Where to linearise: `"rest"`, `"keyframes"`, one state (a file or inline numbers), or one
/// pose file per keyframe.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum LineariseSpec {
    Inline(Vec<f64>),
    Word(String),
    Files(Vec<String>),
}

/// A velocity or acceleration: a file, inline numbers, or one vector on listed vertices.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub(crate) enum FieldSpec {
    Inline(Vec<f64>),
    File(String),
    Uniform(UniformSpec),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct UniformSpec {
    pub uniform: Vec<f64>,
    pub vertices: Option<Vec<usize>>,
}

/// A keyframe.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct KeyframeSpec {
    pub time: f64,
    pub pose: Coordinates,
    pub vertices: Option<Vec<usize>>,
    pub weight: Option<f64>,
    pub velocity: Option<FieldSpec>,
    pub acceleration: Option<FieldSpec>,
}

/// How a piece joins the previous one.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum JointSpec {
    Smooth,
    #[serde(rename = "cross-fade")]
    CrossFade,
    Jump(FieldSpec),
}

/// A piece of a compound motion.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct PieceSpec {
    pub keyframes: Vec<KeyframeSpec>,
    pub fixed: Option<OneOrMany<Selection>>,
    pub sliding: Option<OneOrMany<Selection>>,
    pub joint: Option<JointSpec>,
    pub space: Option<SpaceSpec>,
}

/// The space.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub(crate) enum SpaceSpec {
    Full,
    Reduced { modes_per_keyframe: usize, rank_tol: Option<f64> },
}

/// Rayleigh damping.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct DampingSpec {
    #[serde(default)]
    pub alpha: f64,
    #[serde(default)]
    pub beta: f64,
}
