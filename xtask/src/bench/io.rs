//! The `io` benchmark: load a ≈1M-triangle OBJ and build its topology, against trimesh and
//! libigl (`xtask/peers/load_peer.py`).

use super::BenchRow;
use super::cpu::{CPU_RESOLUTION_SECONDS, Timing, best_of};
use super::peer::{PeerEnv, run_json};
use crate::fixtures::BoxError;
use mesh_core::generate::{TorusParams, torus};
use mesh_core::io::{self, AnyMesh};
use mesh_core::{Topology, VertexAttributes};
use std::path::Path;
use std::time::Instant;

/// Torus resolution: nu·nv·2 = 1,000,000 triangles, 500,000 vertices.
const NU: usize = 1000;
const NV: usize = 500;
/// Repetitions; the best run is reported.
const REPEAT: usize = 3;

/// Peer timings parsed from `load_peer.py`'s JSON.
struct PeerTimes {
    trimesh_load: f64,
    trimesh_topology: f64,
    igl_read: f64,
    igl_topology: f64,
}

/// Run the benchmark; `peer` also sets up and runs the Python peers.
pub fn run(dir: &Path, peer: bool) -> Result<Vec<BenchRow>, BoxError> {
    let file = dir.join("torus_1m.obj");
    eprintln!("bench io: generating torus nu={NU} nv={NV} -> {}", file.display());
    let mesh = torus(&TorusParams { nu: NU, nv: NV, ..Default::default() })?.mesh;
    let triangles = mesh.n_triangles();
    let t0 = Instant::now();
    io::write_tri(&file, &mesh, &VertexAttributes::default())?;
    let write_seconds = t0.elapsed().as_secs_f64();
    drop(mesh);

    eprintln!("bench io: timing io::read and Topology::new (best of {REPEAT})");
    let (load, loaded) = best_of(REPEAT, || io::read(&file));
    let mesh = match loaded?.mesh {
        AnyMesh::Tri(m) => m,
        AnyMesh::Tet(_) => return Err("the OBJ was read back as a tetrahedral mesh".into()),
    };
    let (topo, topology) = best_of(REPEAT, || Topology::new(&mesh));
    if topology.n_edges() == 0 {
        return Err("topology has no edges".into());
    }

    let (peer_times, peer_note) = match run_peer(&file, peer) {
        Ok(Some(p)) => {
            (Some(p), "peer: load_peer.py, wall time (perf_counter), best of 3".to_string())
        }
        Ok(None) => (
            None,
            "peer not run: pass --peer (creates target/peer-venv with xtask/peers/setup.sh, \
             needs PyPI once)"
                .to_string(),
        ),
        Err(e) => (None, format!("peer failed: {e}")),
    };
    let input =
        format!("torus nu={NU} nv={NV}: {triangles} triangles, OBJ written with io::write_tri");
    let ours = "ours: best of 3, rayon default threads";
    let wall = |name: &str, t: &Timing, peer: &str, peer_value: Option<f64>, what: &str| BenchRow {
        name: name.to_string(),
        value: t.wall,
        unit: "s".into(),
        peer: peer_value.map(|_| peer.to_string()),
        peer_value,
        ratio: peer_value.map(|p| p / t.wall),
        notes: format!("{what}; {input}; {ours}, wall; {peer_note}"),
    };
    let cpu = |name: &str, t: &Timing, what: &str| BenchRow {
        name: name.to_string(),
        value: t.cpu.unwrap_or(f64::NAN),
        unit: "s".into(),
        peer: None,
        peer_value: None,
        ratio: None,
        notes: format!(
            "{what}; CPU time user+system of all threads from /proc/self/stat \
             ({CPU_RESOLUTION_SECONDS} s resolution); peers report wall time only"
        ),
    };
    let p = peer_times.as_ref();
    let read_what = "io::read of the OBJ (parse + validate)";
    let topo_what = "Topology::new (edges, incidences, loops, components, orientation)";
    Ok(vec![
        wall("read_obj", &load, "libigl read_triangle_mesh", p.map(|p| p.igl_read), read_what),
        wall(
            "read_obj_vs_trimesh",
            &load,
            "trimesh.load(process=False)",
            p.map(|p| p.trimesh_load),
            read_what,
        ),
        wall("topology", &topo, "libigl edge_topology", p.map(|p| p.igl_topology), topo_what),
        wall(
            "topology_vs_trimesh",
            &topo,
            "trimesh edges_unique + face_adjacency",
            p.map(|p| p.trimesh_topology),
            topo_what,
        ),
        cpu("read_obj_cpu", &load, read_what),
        cpu("topology_cpu", &topo, topo_what),
        BenchRow {
            name: "write_obj".into(),
            value: write_seconds,
            unit: "s".into(),
            peer: None,
            peer_value: None,
            ratio: None,
            notes: format!("io::write_tri, one run, wall (atomic: temp file + rename); {input}"),
        },
    ])
}

/// Run `load_peer.py` when asked (`--peer`) or when its environment already exists.
fn run_peer(file: &Path, requested: bool) -> Result<Option<PeerTimes>, BoxError> {
    let Some(env) = PeerEnv::get(requested)? else { return Ok(None) };
    eprintln!("bench io: running the peer (trimesh, libigl)");
    let repeat = REPEAT.to_string();
    let json =
        run_json(&env, "load_peer.py", &[file.as_os_str(), "--repeat".as_ref(), repeat.as_ref()])?;
    let get = |k: &str| {
        json.get(k).and_then(serde_json::Value::as_f64).ok_or(format!("peer output lacks `{k}`"))
    };
    Ok(Some(PeerTimes {
        trimesh_load: get("trimesh_load_seconds")?,
        trimesh_topology: get("trimesh_topology_seconds")?,
        igl_read: get("igl_read_seconds")?,
        igl_topology: get("igl_topology_seconds")?,
    }))
}
