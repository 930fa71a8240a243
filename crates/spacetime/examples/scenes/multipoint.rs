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
use std::path::Path;

/// Cells per unit length of the walker's voxel grid (cell size 0.05).
const CELLS_PER_UNIT: f64 = 20.0;
/// The walker's voxel grid: 4 cells deep (x, the walking direction), 18 high (y), 10 wide (z).
const GRID: [usize; 3] = [4, 18, 10];
/// Legs are the cells below this layer (y < 0.6); the torso is above.
const HIP_LAYER: usize = 12;
/// Leg A is the cells with z index below 3 (z < 0.15), leg B those from 7 (z > 0.35).
const LEG_A_CELLS: usize = 3;
const LEG_B_FROM: usize = 7;
/// The ankle and hip points of the rest pose in the walking plane (x, y): the leg's centre line.
const ANKLE: [f64; 2] = [0.1, 0.1];
const HIP: [f64; 2] = [0.1, 0.6];
/// Ankle to hip.
const LEG: f64 = 0.5;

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
    let keep = |j: usize, k: usize| j >= HIP_LAYER || k < LEG_A_CELLS || k >= LEG_B_FROM;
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

/// A rigid motion of the walking plane (rotation by `angle` about the z axis through `pivot`,
/// then the pivot moved to `to`), applied as `p + (to − pivot) + (R − I)(p − pivot)` so that
/// the identity and pure translations are exact in floating point (fixed feet keep their
/// coordinates bit for bit across keyframes).
#[derive(Clone, Copy)]
struct Bone {
    pivot: [f64; 2],
    to: [f64; 2],
    angle: f64,
}

impl Bone {
    fn apply(&self, p: &Vec3) -> Vec3 {
        let (s, c) = self.angle.sin_cos();
        let (dx, dy) = (p.x - self.pivot[0], p.y - self.pivot[1]);
        let (tx, ty) = (self.to[0] - self.pivot[0], self.to[1] - self.pivot[1]);
        let rx = (c - 1.0) * dx - s * dy;
        let ry = s * dx + (c - 1.0) * dy;
        Vec3::new(p.x + tx + rx, p.y + ty + ry, p.z)
    }
}

/// One leg's placement: where its ankle goes, the leg's angle (positive: the foot ahead of the
/// hip) and the foot's angle (0: flat on the ground; the leg's angle: rigid with the leg).
#[derive(Clone, Copy)]
struct LegPose {
    ankle: [f64; 2],
    leg_angle: f64,
    foot_angle: f64,
}

impl LegPose {
    /// A foot flat on the ground with its ankle at `x`, the leg at `angle`.
    fn planted(x: f64, angle: f64) -> Self {
        LegPose { ankle: [x, ANKLE[1]], leg_angle: angle, foot_angle: 0.0 }
    }

    /// Where this leg puts the hip.
    fn hip(&self) -> [f64; 2] {
        let (s, c) = self.leg_angle.sin_cos();
        [self.ankle[0] - LEG * s, self.ankle[1] + LEG * c]
    }

    /// A leg hanging from `hip` at `angle`, the foot rigid with it (in the air).
    fn swung(hip: [f64; 2], angle: f64) -> Self {
        let (s, c) = angle.sin_cos();
        LegPose { ankle: [hip[0] + LEG * s, hip[1] - LEG * c], leg_angle: angle, foot_angle: angle }
    }
}

/// The walker's pose map: linear blend skinning of five bones (two feet, two legs, the torso)
/// with C² weights of the rest position — the foot below y = 0.05, blending into the leg up to
/// y = 0.15; the leg into the torso over y ∈ [0.5, 0.7]; across the body leg A (z ≤ 0.15) into
/// leg B (z ≥ 0.35), all by the quintic smoothstep. The torso is carried upright to the hip.
fn walker_pose(rest: &[Vec3], a: LegPose, b: LegPose) -> Vec<Vec3> {
    let hip = {
        let (ha, hb) = (a.hip(), b.hip());
        [0.5 * (ha[0] + hb[0]), 0.5 * (ha[1] + hb[1])]
    };
    let bones = |l: LegPose| {
        (
            Bone { pivot: ANKLE, to: l.ankle, angle: l.foot_angle },
            Bone { pivot: ANKLE, to: l.ankle, angle: l.leg_angle },
        )
    };
    let (foot_a, leg_a) = bones(a);
    let (foot_b, leg_b) = bones(b);
    let torso = Bone { pivot: HIP, to: hip, angle: 0.0 };
    rest.iter()
        .map(|p| {
            let side_a = 1.0 - smoothstep((p.z - 0.15) / 0.2);
            let foot = 1.0 - smoothstep((p.y - 0.05) / 0.1);
            let up = smoothstep((p.y - 0.5) / 0.2);
            let leg = 1.0 - foot - up;
            let mut q = Vec3::zeros();
            for (w, bone) in [
                (foot * side_a, foot_a),
                (leg * side_a, leg_a),
                (foot * (1.0 - side_a), foot_b),
                (leg * (1.0 - side_a), leg_b),
                (up, torso),
            ] {
                if w != 0.0 {
                    q += w * bone.apply(p);
                }
            }
            q
        })
        .collect()
}

/// The two legs' angles when both feet stand on the ground with ankles at `back` and `front`:
/// `sin θ = (front − back) / 2ℓ`, the front leg at `+θ`, the back one at `−θ`.
fn double_support(back: f64, front: f64) -> (LegPose, LegPose) {
    let theta = ((front - back) / (2.0 * LEG)).asin();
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
    let stand = LegPose::planted(ANKLE[0], 0.0);
    let kick = walker_pose(rest, LegPose::swung(HIP, 75f64.to_radians()), stand);
    let (back, front) = double_support(ANKLE[0], ANKLE[0] + 0.4);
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
    let x0 = ANKLE[0];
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
/// by central differences (zero on the vertices fixed on either side).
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
 "model": {{"kind": "shell", "bending": 0.01, "stretch": 100.0, "density": 1.0}},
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
  {{"fixed": [],
   "keyframes": [
{},
{}]}},
  {{"fixed": {{"vertices": {on:?}}},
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
