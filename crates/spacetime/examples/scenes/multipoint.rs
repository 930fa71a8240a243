//! The multi-point scenes of thesis §2.8.3 (Figs. 2.17, 2.19, 2.20), generated from code: a
//! soft body on two legs (StVK tets) posed by analytic maps, and a shell sheet bent by
//! isometric maps. No hand-made data: every keyframe is a formula of the rest positions.
//!
//! * `walk_step.json` / `walk_step_couple.json` (Fig. 2.17): one step with the leg kicked by 75°,
//!   one foot planted; linearised at rest (one-point) and at the keyframes (coupling).
//! * `cloth.json` (Fig. 2.19): hanging from a line, blown up into the air, caught on a cylinder:
//!   three pieces with their own fixed sets, blended, linearised at the keyframes.
//! * `walker_blend.json` / `walker_couple.json` (Fig. 2.20): five steps, 11 keyframes, the
//!   foot on the ground fixed per step.

use super::{Error, points_text, write};
use mesh_core::Vec3;
use mesh_core::generate::{PlateParams, plate};
use mesh_core::io::{AnyMesh, WriteOptions};
use mesh_core::{TetMesh, VertexAttributes};
use spacetime::export::contact_sheet;
use spacetime::multipoint::{Method, Side, fade_boundaries, join_window, switch_times};
use spacetime::{Body, Motion, PreprocessOptions, Scene};
use std::path::Path;
use std::time::Instant;

/// Cells per unit length of the walker's voxel grid (cell size 0.05).
const CELLS_PER_UNIT: f64 = 20.0;
/// The walker's voxel grid: 4 cells deep (x, the walking direction), 18 high (y), 10 wide (z).
const GRID: [usize; 3] = [4, 18, 10];
/// Legs are the cells below this layer (y < 0.6); the torso is above.
const HIP_LAYER: usize = 12;
/// Leg A is the cells with z index below 3 (z < 0.15), leg B those from 7 (z > 0.35).
const LEG_A_CELLS: usize = 3;
const LEG_B_FROM: usize = 7;
/// The foot's bottom centre of the rest pose in the walking plane (x, y), and the hip's height:
/// a leg's centre line runs from (0.1, 0) up to (0.1, 0.6).
const FOOT: [f64; 2] = [0.1, 0.0];
const HIP_HEIGHT: f64 = 0.6;

/// The StVK model of both walking scenes: a soft solid of density 100 under gravity.
const WALKER_MODEL: &str =
    r#"{"kind": "stvk", "young": 20000.0, "poisson": 0.3, "density": 100.0}"#;

/// The quintic smoothstep `6s⁵ − 15s⁴ + 10s³` on `[0, 1]`, clamped outside (C² at both ends).
pub fn smoothstep(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 + s * (6.0 * s - 15.0))
}

/// The body on two legs: a voxel solid (cell 0.05) of two legs 0.2 × 0.6 × 0.15 under a torso
/// 0.2 × 0.3 × 0.5, each cell split into the 6 Kuhn tetrahedra (positively oriented), the used
/// grid vertices numbered x fastest, then y, then z.
pub fn walker_mesh() -> Result<TetMesh, Error> {
    let [nx, ny, nz] = GRID;
    let keep = |j: usize, k: usize| j >= HIP_LAYER || !(LEG_A_CELLS..LEG_B_FROM).contains(&k);
    let m = [nx + 1, ny + 1, nz + 1];
    let node = |i: usize, j: usize, k: usize| i + m[0] * (j + m[1] * k);
    let mut used = vec![false; m[0] * m[1] * m[2]];
    for k in 0..nz {
        for j in 0..ny {
            if keep(j, k) {
                for i in 0..nx {
                    for d in 0..8 {
                        used[node(i + (d & 1), j + ((d >> 1) & 1), k + (d >> 2))] = true;
                    }
                }
            }
        }
    }
    let mut index = vec![usize::MAX; used.len()];
    let mut positions = Vec::new();
    for k in 0..m[2] {
        for j in 0..m[1] {
            for i in 0..m[0] {
                if used[node(i, j, k)] {
                    index[node(i, j, k)] = positions.len();
                    let g = |a: usize| a as f64 / CELLS_PER_UNIT;
                    positions.push(Vec3::new(g(i), g(j), g(k)));
                }
            }
        }
    }
    const PERMS: [[usize; 3]; 6] =
        [[0, 1, 2], [1, 2, 0], [2, 0, 1], [0, 2, 1], [2, 1, 0], [1, 0, 2]];
    let mut tets = Vec::new();
    for k in 0..nz {
        for j in 0..ny {
            if !keep(j, k) {
                continue;
            }
            for i in 0..nx {
                for perm in PERMS {
                    let mut g = [i, j, k];
                    let mut t = [index[node(i, j, k)]; 4];
                    for (s, &axis) in perm.iter().enumerate() {
                        g[axis] += 1;
                        t[s + 1] = index[node(g[0], g[1], g[2])];
                    }
                    let [a, b, c, d] = t.map(|v| positions[v]);
                    if (b - a).dot(&(c - a).cross(&(d - a))) < 0.0 {
                        t.swap(2, 3);
                    }
                    tets.push(t);
                }
            }
        }
    }
    Ok(TetMesh::new(positions, tets)?)
}

/// The angle of a leg's cross-section at rest height `s` (from straight up, positive: the foot
/// ahead of the hip): the foot's angle at the sole, the leg's over `s ∈ [0.2, 0.25]`, upright at
/// the hip (`s = 0.6`), blended by quintic smoothsteps over `[0, 0.2]` (ankle) and
/// `[0.25, 0.6]` (hip). The sole itself (`s = 0`) keeps the foot's angle exactly.
fn leg_angle(s: f64, leg: f64, foot: f64) -> f64 {
    (foot + (leg - foot) * smoothstep(s / 0.2)) * (1.0 - smoothstep((s - 0.25) / 0.35))
}

/// `C(y) − (0, y)` for the bent centre line `C(y) = ∫₀^y (−sin θ(s), cos θ(s)) ds` of a leg
/// (composite Simpson, 1000 intervals per unit height; exactly 0 while `θ ≡ 0`).
fn centre_offset(y: f64, leg: f64, foot: f64) -> [f64; 2] {
    let n = 2 * ((500.0 * y).ceil() as usize).max(1);
    let h = y / n as f64;
    let mut sum = [0.0, 0.0];
    for i in 0..=n {
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        let t = leg_angle(i as f64 * h, leg, foot);
        sum[0] -= w * t.sin();
        sum[1] += w * (t.cos() - 1.0);
    }
    [sum[0] * h / 3.0, sum[1] * h / 3.0]
}

/// One leg's placement: where its sole's centre goes, the leg's angle and the foot's (0: flat
/// on the ground; the leg's angle: rigid with the leg, in the air).
#[derive(Clone, Copy)]
struct LegPose {
    sole: [f64; 2],
    leg: f64,
    foot: f64,
}

impl LegPose {
    /// A foot flat on the ground with its sole's centre at `x`, the leg at `angle`.
    fn planted(x: f64, angle: f64) -> Self {
        LegPose { sole: [x, 0.0], leg: angle, foot: 0.0 }
    }

    /// Where this leg puts the hip.
    fn hip(&self) -> [f64; 2] {
        let d = centre_offset(HIP_HEIGHT, self.leg, self.foot);
        [self.sole[0] + d[0], self.sole[1] + HIP_HEIGHT + d[1]]
    }

    /// A leg hanging from `hip` at `angle`, the foot rigid with it (in the air).
    fn swung(hip: [f64; 2], angle: f64) -> Self {
        let d = centre_offset(HIP_HEIGHT, angle, angle);
        LegPose { sole: [hip[0] - d[0], hip[1] - HIP_HEIGHT - d[1]], leg: angle, foot: angle }
    }

    /// A rest point `p` of this leg: on the bent centre line at its height, its cross-section
    /// rotated by the angle there — written as `p + shift + (C(y) − (0, y)) + (R − I)(x − 0.1)`
    /// so that a flat planted sole is a pure translation, exact in floating point.
    fn place(&self, p: &Vec3) -> Vec3 {
        let d = centre_offset(p.y, self.leg, self.foot);
        let (s, c) = leg_angle(p.y, self.leg, self.foot).sin_cos();
        let dx = p.x - FOOT[0];
        let shift = [self.sole[0] - FOOT[0], self.sole[1] - FOOT[1]];
        Vec3::new(p.x + shift[0] + d[0] + (c - 1.0) * dx, p.y + shift[1] + d[1] + s * dx, p.z)
    }
}

/// The walker's pose map: each leg bent as a beam (cross-sections stay planar and rigid,
/// rotating with the centre line's tangent, [`leg_angle`]), the torso carried upright to the
/// hip (the mean of the two legs' hips; they agree for the poses built here).
fn walker_pose(rest: &[Vec3], a: LegPose, b: LegPose) -> Vec<Vec3> {
    let (ha, hb) = (a.hip(), b.hip());
    let hip = [0.5 * (ha[0] + hb[0]), 0.5 * (ha[1] + hb[1])];
    let shift = Vec3::new(hip[0] - FOOT[0], hip[1] - HIP_HEIGHT, 0.0);
    rest.iter()
        .map(|p| {
            if p.y >= HIP_HEIGHT {
                p + shift
            } else if p.z < 0.25 {
                a.place(p)
            } else {
                b.place(p)
            }
        })
        .collect()
}

/// The two legs' angles when both feet stand on the ground with soles at `back` and `front`:
/// the front leg at `+θ`, the back one at `−θ`, `θ` (bisection) such that both reach one hip,
/// `∫ sin θ(s) ds = (front − back)/2`.
fn double_support(back: f64, front: f64) -> (LegPose, LegPose) {
    let half = 0.5 * (front - back);
    let (mut lo, mut hi) = (0.0, std::f64::consts::FRAC_PI_2);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if -centre_offset(HIP_HEIGHT, mid, 0.0)[0] < half {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let theta = 0.5 * (lo + hi);
    (LegPose::planted(back, -theta), LegPose::planted(front, theta))
}

/// The bottom vertices (y = 0) of leg A (`a = true`) or leg B.
fn sole(rest: &[Vec3], a: bool) -> Vec<usize> {
    (0..rest.len()).filter(|&v| rest[v].y == 0.0 && ((rest[v].z < 0.25) == a)).collect()
}

/// `(x_{k+1} − x_{k−1}) / (t_{k+1} − t_{k−1})`, or one-sided at the ends, zero on `still`.
fn finite_difference(poses: &[Vec<Vec3>], times: &[f64], k: usize, still: &[usize]) -> Vec<Vec3> {
    let (i, j) = (k.saturating_sub(1), (k + 1).min(poses.len() - 1));
    let dt = times[j] - times[i];
    let mut v: Vec<Vec3> = poses[i].iter().zip(&poses[j]).map(|(p, q)| (q - p) / dt).collect();
    for &s in still {
        v[s] = Vec3::zeros();
    }
    v
}

fn msh(dir: &Path, name: &str, mesh: TetMesh) -> Result<(), Error> {
    let any = AnyMesh::Tet(mesh);
    mesh_core::io::write(
        &dir.join(name),
        &any,
        &VertexAttributes::default(),
        &WriteOptions::default(),
    )?;
    Ok(())
}

/// `walk_step.json` and `walk_step_couple.json`: rest, leg A kicked forward by 75° (foot rigid
/// with it), then planted 0.4 ahead of foot B, which is fixed throughout.
fn walk_step(dir: &Path, rest: &[Vec3]) -> Result<(), Error> {
    let stand = LegPose::planted(FOOT[0], 0.0);
    let kick = walker_pose(rest, LegPose::swung([FOOT[0], HIP_HEIGHT], 75f64.to_radians()), stand);
    let (back, front) = double_support(FOOT[0], FOOT[0] + 0.4);
    let planted = walker_pose(rest, front, back);
    write(dir, "walk_step_kick.txt", &points_text(&kick))?;
    write(dir, "walk_step_planted.txt", &points_text(&planted))?;
    let fixed = sole(rest, false);
    for (name, extra) in [
        ("walk_step.json", ""),
        ("walk_step_couple.json", "\n \"method\": \"couple\",\n \"linearise_at\": \"keyframes\","),
    ] {
        let text = format!(
            r#"{{"version": 1,
 "mesh": "walker.msh",
 "model": {WALKER_MODEL},
 "gravity": [0, -9.81, 0],{extra}
 "fixed": {{"vertices": {fixed:?}}},
 "keyframes": [
  {{"time": 0.0, "pose": "walker.msh"}},
  {{"time": 0.6, "pose": "walk_step_kick.txt"}},
  {{"time": 1.2, "pose": "walk_step_planted.txt"}}],
 "space": {{"kind": "reduced", "modes_per_keyframe": 8}}}}
"#
        );
        write(dir, name, &text)?;
    }
    Ok(())
}

/// The walker's 11 keyframes (every 0.4 s) and which foot stands in each of the five steps
/// (`true`: A). Steps: A 0.1 → 0.4, B 0.1 → 0.7, A 0.4 → 1.0, B 0.7 → 1.3, A 1.0 → 1.3; at each
/// step's middle keyframe the hip is above the standing foot and the swinging leg is kicked
/// forward by 45°; between steps both feet stand (the joint keyframes).
pub fn walker_keyframes(rest: &[Vec3]) -> (Vec<f64>, Vec<Vec<Vec3>>, [bool; 5]) {
    let x0 = FOOT[0];
    let (mut a, mut b) = (x0, x0);
    let stance = [false, true, false, true, false];
    let targets = [x0 + 0.3, x0 + 0.6, x0 + 0.9, x0 + 1.2, x0 + 1.2];
    let mut poses = vec![rest.to_vec()];
    for (step, &stand_a) in stance.iter().enumerate() {
        let standing = if stand_a { a } else { b };
        let stand = LegPose::planted(standing, 0.0);
        let swing = LegPose::swung(stand.hip(), 45f64.to_radians());
        let (pa, pb) = if stand_a { (stand, swing) } else { (swing, stand) };
        poses.push(walker_pose(rest, pa, pb));
        let land = targets[step];
        if stand_a {
            b = land
        } else {
            a = land
        }
        if a == b {
            // Feet together: the rest pose carried forward.
            let d = Vec3::new(a - x0, 0.0, 0.0);
            poses.push(rest.iter().map(|p| p + d).collect());
        } else {
            let (back, front) = double_support(a.min(b), a.max(b));
            let (pa, pb) = if a < b { (back, front) } else { (front, back) };
            poses.push(walker_pose(rest, pa, pb));
        }
    }
    let times = (0..poses.len()).map(|k| 0.4 * k as f64).collect();
    (times, poses, stance)
}

/// `walker_blend.json` and `walker_couple.json`: five pieces of three keyframes sharing their
/// joints; the standing foot fixed per piece; velocities at every piece's ends from finite
/// differences of the keyframes (central inside, one-sided at the ends), zero on the feet that
/// stand there.
fn walker(dir: &Path, rest: &[Vec3]) -> Result<(), Error> {
    let (times, poses, stance) = walker_keyframes(rest);
    let soles = [sole(rest, false), sole(rest, true)];
    let mut names = vec!["\"walker.msh\"".to_string()];
    for (k, pose) in poses.iter().enumerate().skip(1) {
        let name = format!("walker_k{k:02}.txt");
        write(dir, &name, &points_text(pose))?;
        names.push(format!("{name:?}"));
    }
    let mut velocity = vec![String::new(); poses.len()];
    for k in (0..poses.len()).step_by(2) {
        // Both feet stand at a joint keyframe and at the ends.
        let still: Vec<usize> = soles.concat();
        let name = format!("walker_v{k:02}.txt");
        write(dir, &name, &points_text(&finite_difference(&poses, &times, k, &still)))?;
        velocity[k] = format!(", \"velocity\": {name:?}");
    }
    for (name, method) in [("walker_blend.json", "blend"), ("walker_couple.json", "couple")] {
        let mut pieces = Vec::new();
        for (p, &stand_a) in stance.iter().enumerate() {
            let fixed = &soles[usize::from(stand_a)];
            let key = |k: usize| {
                format!("    {{\"time\": {:?}, \"pose\": {}{}}}", times[k], names[k], velocity[k])
            };
            let first = if p == 0 { 0 } else { 2 * p + 1 };
            let keys: Vec<String> = (first..=2 * p + 2).map(key).collect();
            pieces.push(format!(
                "  {{\"fixed\": {{\"vertices\": {fixed:?}}},\n   \"keyframes\": [\n{}]}}",
                keys.join(",\n")
            ));
        }
        let text = format!(
            r#"{{"version": 1,
 "mesh": "walker.msh",
 "model": {WALKER_MODEL},
 "gravity": [0, -9.81, 0],
 "method": "{method}",
 "linearise_at": "keyframes",
 "space": {{"kind": "reduced", "modes_per_keyframe": 6}},
 "pieces": [
{}]}}
"#,
            pieces.join(",\n")
        );
        write(dir, name, &text)?;
    }
    Ok(())
}

/// A sheet point at arc length `s` along a planar curve of constant curvature `kappa` that
/// starts at `start` with direction angle `angle` (measured from straight down, towards +z),
/// in the (y, z) plane.
fn arc(start: [f64; 2], angle: f64, kappa: f64, s: f64) -> [f64; 2] {
    // Direction (y, z) = (−cos β, sin β), β = angle + κσ; integrated in closed form.
    if kappa.abs() < 1e-12 {
        let (sn, c) = angle.sin_cos();
        return [start[0] - s * c, start[1] + s * sn];
    }
    let b = angle + kappa * s;
    [start[0] - (b.sin() - angle.sin()) / kappa, start[1] - (b.cos() - angle.cos()) / kappa]
}

/// The cloth's cylinder: axis along x through (y, z) = (0.9, 1.4), radius 0.2.
const CYLINDER: [f64; 3] = [0.9, 1.4, 0.2];

/// The sheet `v ↦ (y, z)` of a column draped over the cylinder: the band `|v − ½| ≤ πr/2` on
/// the top half of the cylinder, the rest hanging down from the tangent points, curling by
/// `curl_left` / `curl_right` (curvature; 0 hangs straight). Isometric in v.
fn draped(v: f64, curl_left: f64, curl_right: f64) -> [f64; 2] {
    let [cy, cz, r] = CYLINDER;
    // The lower edge (v = 0) on the +z side, as in the arch.
    let s = 0.5 - v;
    let half = 0.5 * std::f64::consts::PI * r;
    if s.abs() <= half {
        let g = s / r;
        [cy + r * g.cos(), cz + r * g.sin()]
    } else if s > 0.0 {
        arc([cy, cz + r], 0.0, -curl_right, s - half)
    } else {
        // Mirror: the −z side hangs from (cy, cz − r).
        let [y, z] = arc([cy, -(cz - r)], 0.0, -curl_left, -s - half);
        [y, -z]
    }
}

/// `cloth.json` (Fig. 2.19): a 1 × 1 shell sheet (16 × 16 cells, 289 vertices) in the plane
/// z = 0, hanging from its top edge y = 1. Piece 1 (top edge fixed): hanging, swinging out,
/// blown up to horizontal; piece 2 (free): flying up and forward as an arch, then caught over a
/// cylinder; piece 3 (the vertices on the cylinder fixed): the hanging sides swing and settle.
/// `blend`, linearised at the keyframes, gravity on, full space; velocities at the two joints
/// by central differences (zero on the vertices fixed on either side); both joints cross-faded.
fn cloth(dir: &Path) -> Result<(), Error> {
    let sheet = plate(&PlateParams { n: 16, size: 1.0, jitter: 0.0, seed: 0 })?.mesh;
    mesh_core::io::write_tri(&dir.join("cloth.obj"), &sheet, &VertexAttributes::default())?;
    let rest = sheet.positions().to_vec();
    // Each pose maps a rest point (u, v) = (x, y) to a point with x = u.
    let column = |f: &dyn Fn(f64) -> [f64; 2]| -> Vec<Vec3> {
        rest.iter()
            .map(|p| {
                let [y, z] = f(p.y);
                Vec3::new(p.x, y, z)
            })
            .collect()
    };
    // Hanging: arc length from the top s = 1 − v.
    let swing = column(&|v| arc([1.0, 0.0], 0.0, 0.8, 1.0 - v));
    let blown = column(&|v| arc([1.0, 0.0], 1.3, 0.6, 1.0 - v));
    let arch = column(&|v| {
        // An arch of curvature 1.5 whose middle (v = ½) is at (1.7, 1.1), horizontal there,
        // the lower edge (v = 0) ahead as in the blown pose.
        let g = 1.5 * (v - 0.5);
        [1.7 + (g.cos() - 1.0) / 1.5, 1.1 - g.sin() / 1.5]
    });
    let caught = column(&|v| draped(v, 0.0, 0.0));
    let swaying = column(&|v| draped(v, 1.2, 0.8));
    let times = [0.0, 0.6, 1.2, 1.8, 2.4, 3.0, 3.6];
    let poses = [rest.clone(), swing, blown, arch, caught.clone(), swaying, caught];
    let names = [
        "cloth.obj",
        "cloth_swing.txt",
        "cloth_blown.txt",
        "cloth_arch.txt",
        "cloth_caught.txt",
        "cloth_sway.txt",
    ];
    for (k, name) in names.iter().enumerate().skip(1) {
        write(dir, name, &points_text(&poses[k]))?;
    }
    let top: Vec<usize> = (0..rest.len()).filter(|&v| rest[v].y == 1.0).collect();
    let half = 0.5 * std::f64::consts::PI * CYLINDER[2];
    // On the cylinder: strictly inside the contact band (the tangent rows hang free).
    let on: Vec<usize> =
        (0..rest.len()).filter(|&v| (rest[v].y - 0.5).abs() < half - 1e-9).collect();
    write(dir, "cloth_v2.txt", &points_text(&finite_difference(&poses, &times, 2, &top)))?;
    write(dir, "cloth_v4.txt", &points_text(&finite_difference(&poses, &times, 4, &on)))?;
    let key = |k: usize, pose: &str, extra: &str| {
        format!("    {{\"time\": {:?}, \"pose\": \"{pose}\"{extra}}}", times[k])
    };
    let text = format!(
        r#"{{"version": 1,
 "mesh": "cloth.obj",
 "model": {{"kind": "shell", "bending": 1.0, "stretch": 100.0, "density": 1.0}},
 "gravity": [0, -9.81, 0],
 "method": "blend",
 "linearise_at": "keyframes",
 "space": {{"kind": "full"}},
 "pieces": [
  {{"fixed": {{"vertices": {top:?}}},
   "keyframes": [
{},
{},
{}]}},
  {{"fixed": [], "joint": "cross-fade",
   "keyframes": [
{},
{}]}},
  {{"fixed": {{"vertices": {on:?}}}, "joint": "cross-fade",
   "keyframes": [
{},
{}]}}]}}
"#,
        key(0, names[0], ""),
        key(1, names[1], ""),
        key(2, names[2], ", \"velocity\": \"cloth_v2.txt\""),
        key(3, names[3], ""),
        key(4, names[4], ", \"velocity\": \"cloth_v4.txt\""),
        key(5, names[5], ""),
        key(6, names[4], ""),
    );
    write(dir, "cloth.json", &text)
}

/// Write the multi-point scenes, their meshes, poses and velocities into `dir`.
pub fn generate(dir: &Path) -> Result<(), Error> {
    let mesh = walker_mesh()?;
    let rest = mesh.positions().to_vec();
    msh(dir, "walker.msh", mesh)?;
    walk_step(dir, &rest)?;
    walker(dir, &rest)?;
    cloth(dir)
}

/// The multi-point scenes, in the order of `docs/spacetime.md`, "Multi-point scenes".
pub const SCENES: [&str; 5] = [
    "walk_step.json",
    "walk_step_couple.json",
    "cloth.json",
    "walker_blend.json",
    "walker_couple.json",
];

/// The cells whose size is measured (tetrahedra of a solid, triangles of a shell) and the
/// edges of the body.
fn cells_and_edges(body: &Body) -> (Vec<Vec<usize>>, Vec<[usize; 2]>) {
    let cells: Vec<Vec<usize>> = match body {
        Body::Stvk { mesh, .. } => mesh.tets().iter().map(|t| t.to_vec()).collect(),
        Body::Shell { mesh, .. } => mesh.triangles().iter().map(|t| t.to_vec()).collect(),
        _ => Vec::new(),
    };
    let mut edges: Vec<[usize; 2]> = cells
        .iter()
        .flat_map(|c| {
            (0..c.len())
                .flat_map(move |i| (i + 1..c.len()).map(move |j| [c[i].min(c[j]), c[i].max(c[j])]))
        })
        .collect();
    edges.sort_unstable();
    edges.dedup();
    (cells, edges)
}

/// A tetrahedron's signed volume or a triangle's area.
fn size(c: &[usize], p: &[Vec3]) -> f64 {
    if c.len() == 4 {
        (p[c[1]] - p[c[0]]).dot(&(p[c[2]] - p[c[0]]).cross(&(p[c[3]] - p[c[0]]))) / 6.0
    } else {
        0.5 * (p[c[1]] - p[c[0]]).cross(&(p[c[2]] - p[c[0]])).norm()
    }
}

/// The artifact measures of one state against the rest state: the relative change of the
/// total size of `region` (volume or area), and the largest relative edge-length change.
struct Distortion {
    size_change: f64,
    edge_strain: f64,
}

fn distortion(
    p: &[Vec3],
    rest: &[Vec3],
    region: &[Vec<usize>],
    edges: &[[usize; 2]],
) -> Distortion {
    let total = |q: &[Vec3]| region.iter().map(|c| size(c, q)).sum::<f64>();
    let edge_strain = edges
        .iter()
        .map(|&[a, b]| ((p[a] - p[b]).norm() / (rest[a] - rest[b]).norm() - 1.0).abs())
        .fold(0.0, f64::max);
    Distortion { size_change: total(p) / total(rest) - 1.0, edge_strain }
}

/// `[min, max]` of a sequence.
fn range(v: impl Iterator<Item = f64>) -> [f64; 2] {
    v.fold([f64::INFINITY, f64::NEG_INFINITY], |r, x| [r[0].min(x), r[1].max(x)])
}

/// The largest jump of `x`, `ẋ`, `ẍ` (over all coordinates) between the one-sided limits at
/// `times`, and the largest `|ẍ|` there (the scale the jumps compare with).
fn jumps(motion: &Motion, times: &[f64]) -> Result<[f64; 4], Error> {
    changes(motion, times, 0.0)
}

/// [`jumps`] between `t − ε` (from the left) and `t + ε` (from the right): for a C² motion
/// the ẍ change shrinks like `ε`, at a jump it does not.
fn changes(motion: &Motion, times: &[f64], eps: f64) -> Result<[f64; 4], Error> {
    let mut out = [0.0f64; 4];
    for &t in times {
        let (l, r) = (motion.jet(t - eps, Side::Left)?, motion.jet(t + eps, Side::Right)?);
        let d =
            |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        out[0] = out[0].max(d(&l.x, &r.x));
        out[1] = out[1].max(d(&l.v, &r.v));
        out[2] = out[2].max(d(&l.a, &r.a));
        out[3] = out[3].max(l.a.iter().fold(0.0f64, |m, a| m.max(a.abs())));
    }
    Ok(out)
}

/// Animate every multi-point scene of `dir` and print the figures of `docs/spacetime.md`, "Multi-point scenes"
/// (a Markdown table); with `pictures`, write each scene's contact sheet there.
pub fn figures(dir: &Path, pictures: Option<&Path>) -> Result<(), Error> {
    println!("| scene | figure | value |\n|---|---|---|");
    for name in SCENES {
        let scene = Scene::load(&dir.join(name))?;
        let prepared = scene.preprocess(&PreprocessOptions::default(), &eigen::NoProgress)?;
        let anim = &prepared.animation;
        // The update: the median of 5 solves (the first projects the keyframes).
        let mut seconds = Vec::new();
        let mut motion = anim.solve()?;
        for _ in 0..5 {
            let start = Instant::now();
            motion = anim.solve()?;
            seconds.push(start.elapsed().as_secs_f64());
        }
        seconds.sort_by(f64::total_cmp);
        println!(
            "| {name} | method; preprocess; update (median of 5) | {}; {:.2} s; {:.2} ms |",
            anim.method.name(),
            prepared.seconds,
            1e3 * seconds[2]
        );
        for (p, piece) in anim.pieces.iter().enumerate() {
            let models =
                if piece.models.is_empty() { vec![piece.model] } else { piece.models.clone() };
            let rows: Vec<String> = models
                .iter()
                .map(|&m| {
                    let model = &anim.models[m];
                    let values = model.eigenvalues();
                    // Below −10⁻⁹ of the largest |λ| (the rounding noise of a dense solve is
                    // ~ε·λ_max ≈ 2·10⁻¹⁶ λ_max), so the noise of rigid modes is not counted.
                    let scale = values.iter().fold(0.0f64, |m, l| m.max(l.abs()));
                    let low = values.iter().copied().fold(f64::INFINITY, f64::min);
                    let negative = values.iter().filter(|&&l| l < -1e-9 * scale).count();
                    format!("{}: {low:.4e} ({negative} < 0)", prepared.model_states[m])
                })
                .collect();
            println!(
                "| {name} | piece {p}: dimension; smallest λ per model (count of λ < 0) | {}; {} |",
                anim.models[models[0]].dim(),
                rows.join("; ")
            );
        }
        let report = motion.report(anim)?;
        println!("| {name} | keyframe error (hard keyframes) | {:.1e} |", report.keyframe_error);
        // C² at the fade boundaries (blend) or switches (couple) inside the pieces, and C¹ at
        // the joints between pieces.
        // The knots of every piece (a later piece's joint first), as the motion has them.
        let knots: Vec<&[f64]> = (0..anim.pieces.len()).filter_map(|p| motion.knots(p)).collect();
        let inside: Vec<f64> = knots
            .iter()
            .flat_map(|k| match anim.method {
                Method::Blend => fade_boundaries(k),
                Method::Couple => switch_times(k),
                _ => Vec::new(),
            })
            .collect();
        if !inside.is_empty() {
            let [x, v, a, scale] = jumps(&motion, &inside)?;
            println!(
                "| {name} | largest jump of x, ẋ, ẍ at the {} {} (largest abs ẍ there) | {x:.1e}, {v:.1e}, {a:.1e} ({scale:.2}) |",
                inside.len(),
                if anim.method == Method::Blend { "fade boundaries" } else { "switches" }
            );
        }
        // Cross-faded joints: C² at the joint and the end of its window (the ẍ change over
        // t ± ε shrinks like ε).
        let faded: Vec<f64> = (1..knots.len())
            .filter(|&p| anim.pieces[p].joint == spacetime::Joint::CrossFade)
            .flat_map(|p| {
                let (lo, hi) = join_window(knots[p][0], knots[p][1]);
                [lo, hi]
            })
            .collect();
        if !faded.is_empty() {
            let (a5, a6) = (changes(&motion, &faded, 1e-5)?[2], changes(&motion, &faded, 1e-6)?[2]);
            println!(
                "| {name} | largest ẍ change over t ± 1e-5 s; over t ± 1e-6 s, at the {} cross-faded joints and their window ends (largest abs ẍ there) | {a5:.1e}; {a6:.1e} ({:.2}) |",
                faded.len() / 2,
                jumps(&motion, &faded)?[3]
            );
        }
        let joints: Vec<f64> = (1..knots.len())
            .filter(|&p| anim.pieces[p].joint != spacetime::Joint::CrossFade)
            .map(|p| knots[p][0])
            .collect();
        if !joints.is_empty() {
            let [x, v, a, scale] = jumps(&motion, &joints)?;
            println!(
                "| {name} | largest jump of x, ẋ, ẍ at the {} joints (largest abs ẍ there) | {x:.1e}, {v:.1e}, {a:.1e} ({scale:.2}) |",
                joints.len()
            );
        }
        // The artifact of linearisation: sizes and edge lengths of 600 frames against the
        // range of the keyframes'.
        let rest = scene.body.points(&scene.body.rest_state())?;
        let (cells, edges) = cells_and_edges(&scene.body);
        let kicked: Vec<Vec<usize>> = cells
            .iter()
            .filter(|c| c.iter().all(|&v| rest[v].z < 0.25 && rest[v].y < 0.6))
            .cloned()
            .collect();
        let regions: Vec<(&str, &[Vec<usize>])> = if matches!(scene.body, Body::Stvk { .. }) {
            vec![("volume of the body", &cells), ("volume of leg A", &kicked)]
        } else {
            vec![("area of the sheet", &cells)]
        };
        let (a, b) = (motion.start(), motion.end());
        let times: Vec<f64> = (0..=600).map(|k| (a + (b - a) * k as f64 / 600.0).min(b)).collect();
        let frames = motion.frames(&times)?;
        let n = motion.n();
        let frame_points: Vec<Vec<Vec3>> =
            frames.chunks_exact(n).map(|x| scene.body.points(x)).collect::<Result<_, _>>()?;
        let key_points: Vec<Vec<Vec3>> = scene
            .keyframe_times()
            .iter()
            .map(|&t| scene.body.points(&motion.frame(t)?))
            .collect::<Result<_, _>>()?;
        for (label, region) in regions {
            let of = |ps: &[Vec<Vec3>]| {
                let d: Vec<Distortion> =
                    ps.iter().map(|p| distortion(p, &rest, region, &edges)).collect();
                (range(d.iter().map(|d| d.size_change)), range(d.iter().map(|d| d.edge_strain)))
            };
            let ((fk, ek), (ff, ef)) = (of(&key_points), of(&frame_points));
            let outside = (ff[1] - fk[1]).max(fk[0] - ff[0]).max(0.0);
            println!(
                "| {name} | {label} vs rest: keyframes' range; frames' range; frames outside the keyframes' range by | {:+.1} … {:+.1} %; {:+.1} … {:+.1} %; {:.1} % |",
                100.0 * fk[0],
                100.0 * fk[1],
                100.0 * ff[0],
                100.0 * ff[1],
                100.0 * outside
            );
            if label != "volume of leg A" {
                println!(
                    "| {name} | largest edge-length change vs rest: keyframes; frames | {:.1} %; {:.1} % |",
                    100.0 * ek[1],
                    100.0 * ef[1]
                );
            }
        }
        if let Some(out) = pictures {
            std::fs::create_dir_all(out)?;
            let png = contact_sheet(&scene.body, &motion, &scene.keyframe_times(), 8, 240)?;
            let file = out.join(name.replace(".json", ".png"));
            mesh_core::io::write_atomic(&file, &png)?;
            println!("wrote {}", file.display());
        }
    }
    Ok(())
}
