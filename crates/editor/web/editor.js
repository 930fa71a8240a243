// editor.js — the page of `modal serve` (docs/editor.md), one plain ES module:
//
// 1. the wire protocol: the binary mesh (`MODALMS1`) and frames (`MODALFR1`), fetches with
//    readable errors, and the update queue (at most one `POST /api/update` in flight, the edits
//    made meanwhile merged into one pending edit);
// 2. the three.js view: the surface shaded, the camera framed on the scene's bounds (and the
//    motion's) with OrbitControls, x(t) = base + Σ_k w_k(t) T_k for representation "targets"
//    (three.js morph targets on a GPU; formed in JavaScript on a software renderer, where that
//    is several times faster, see `View`), or the positions per frame ("positions": rods, the
//    lamp, full spaces), interpolated linearly between samples;
// 3. the page: preprocess progress, playback (play/pause, scrubber), the timeline whose keyframe
//    markers are dragged to new times, the sliders (stiffness on a log scale, damping α and β,
//    soft weights), the velocity editors, the error message, and the test/bench hooks on
//    `window.modalEditor` (crates/editor/browser/ drives them in headless Chromium).
//
// Every edit sends only the changed parameters; the server re-solves the wiggly splines and
// answers the new q(t) for the frames, which replace the old ones at once.

import * as THREE from 'three';
import { OrbitControls } from '/assets/three/OrbitControls.js';

// =============================================================================================
// The wire protocol
// =============================================================================================

/** An error whose message is fit to show the user as is (`#error`). */
class WireError extends Error {
  /**
   * @param {string} message readable text
   * @param {{status?: number, serverText?: string, network?: boolean}} info
   *   `status`: the HTTP status (absent for a network failure); `serverText`: the server's own
   *   error text (the `error` of a 422 JSON body); `network`: the request never got an answer.
   */
  constructor(message, info = {}) {
    super(message);
    this.name = 'WireError';
    this.status = info.status;
    this.serverText = info.serverText;
    this.network = Boolean(info.network);
    this.detail = info.detail ?? message; // for a network failure: the request and the cause
  }
}

// ---------------------------------------------------------------------------------------------
// Fetches
// ---------------------------------------------------------------------------------------------

/** `fetch`, turning a network failure into a readable WireError. */
async function fetchOrExplain(url, init) {
  try {
    return await fetch(url, { cache: 'no-store', ...init });
  } catch (e) {
    const detail = `${init?.method ?? 'GET'} ${url}: ${e.message}`;
    throw new WireError(`server not reachable (${detail})`, { network: true, detail });
  }
}

/** Turns a non-2xx answer into a WireError carrying the server's text. */
async function explainBadAnswer(url, response) {
  let serverText = '';
  try {
    const body = await response.text();
    try {
      serverText = JSON.parse(body).error ?? body;
    } catch {
      serverText = body;
    }
  } catch {
    // The body could not be read: the status alone must do.
  }
  serverText = String(serverText).trim();
  const detail = serverText ? `: ${serverText}` : '';
  return new WireError(`${url} answered ${response.status} ${response.statusText}${detail}`, {
    status: response.status,
    serverText,
  });
}

/** GET a JSON document. */
async function fetchJson(url) {
  const response = await fetchOrExplain(url);
  if (!response.ok) throw await explainBadAnswer(url, response);
  return response.json();
}

/** GET a binary document as an ArrayBuffer. */
async function fetchBinary(url) {
  const response = await fetchOrExplain(url);
  if (!response.ok) throw await explainBadAnswer(url, response);
  return response.arrayBuffer();
}

// ---------------------------------------------------------------------------------------------
// Binary formats (all little-endian; typed arrays are views on the received buffer, which is
// fine on every little-endian host, i.e. every browser platform in use)
// ---------------------------------------------------------------------------------------------

/** Reads the 8-byte ASCII magic at the start of a buffer. */
function readMagic(buffer) {
  return String.fromCharCode(...new Uint8Array(buffer, 0, Math.min(8, buffer.byteLength)));
}

/** Checks that `buffer` holds exactly `expected` bytes, else throws a readable error. */
function expectLength(what, buffer, expected) {
  if (buffer.byteLength !== expected) {
    throw new WireError(`${what}: ${buffer.byteLength} bytes, the header announces ${expected}`);
  }
}

/**
 * Parses `GET /api/mesh`:
 * `"MODALMS1" u32 N, E, P, K; f32 base[N*3]; u32 index[E*P]; f32 targets[K*N*3]`.
 * @returns {{vertexCount: number, elementCount: number, perElement: number, targetCount: number,
 *            base: Float32Array, index: Uint32Array, targets: Float32Array}}
 */
function parseMesh(buffer) {
  if (buffer.byteLength < 24 || readMagic(buffer) !== 'MODALMS1') {
    throw new WireError('/api/mesh: not a MODALMS1 mesh');
  }
  const header = new DataView(buffer, 8, 16);
  const vertexCount = header.getUint32(0, true);
  const elementCount = header.getUint32(4, true);
  const perElement = header.getUint32(8, true);
  const targetCount = header.getUint32(12, true);
  const baseOffset = 24;
  const indexOffset = baseOffset + vertexCount * 3 * 4;
  const targetsOffset = indexOffset + elementCount * perElement * 4;
  expectLength('/api/mesh', buffer, targetsOffset + targetCount * vertexCount * 3 * 4);
  return {
    vertexCount,
    elementCount,
    perElement,
    targetCount,
    base: new Float32Array(buffer, baseOffset, vertexCount * 3),
    index: new Uint32Array(buffer, indexOffset, elementCount * perElement),
    targets: new Float32Array(buffer, targetsOffset, targetCount * vertexCount * 3),
  };
}

/**
 * Parses frames (`GET /api/frames`, `POST /api/update`):
 * `"MODALFR1" u32 F, W, S, 0; f64 start, end; f32 times[F]; f32 values[F*W]`.
 * @returns {{frameCount: number, width: number, serial: number, start: number, end: number,
 *            times: Float32Array, values: Float32Array, checksum: number}}
 */
function parseFrames(buffer) {
  if (buffer.byteLength < 40 || readMagic(buffer) !== 'MODALFR1') {
    throw new WireError('frames: not a MODALFR1 frame block');
  }
  const header = new DataView(buffer, 8, 32);
  const frameCount = header.getUint32(0, true);
  const width = header.getUint32(4, true);
  const serial = header.getUint32(8, true);
  const start = header.getFloat64(16, true);
  const end = header.getFloat64(24, true);
  const timesOffset = 40;
  const valuesOffset = timesOffset + frameCount * 4;
  expectLength('frames', buffer, valuesOffset + frameCount * width * 4);
  if (frameCount < 1) throw new WireError('frames: no frame');
  const values = new Float32Array(buffer, valuesOffset, frameCount * width);
  return {
    frameCount,
    width,
    serial,
    start,
    end,
    times: new Float32Array(buffer, timesOffset, frameCount),
    values,
    checksum: checksumOf(values),
  };
}

/**
 * A number that changes when any value changes (tests compare it across edits): the values
 * summed with small position-dependent weights, so a permutation changes it too.
 */
function checksumOf(values) {
  let sum = 0;
  for (let i = 0; i < values.length; i++) sum += values[i] * (1 + (i % 7) * 0.125);
  return sum;
}

// ---------------------------------------------------------------------------------------------
// The update queue
// ---------------------------------------------------------------------------------------------

/**
 * Merges edit `b` into edit `a` (both in the `POST /api/update` shape; `b` is newer and wins
 * field by field, keyframes merged by id). Returns a new object.
 */
function mergeEdits(a, b) {
  const merged = { ...a, ...b };
  delete merged.keyframes;
  const byId = new Map();
  for (const change of [...(a.keyframes ?? []), ...(b.keyframes ?? [])]) {
    byId.set(change.id, { ...(byId.get(change.id) ?? {}), ...change });
  }
  if (byId.size > 0) merged.keyframes = [...byId.values()].sort((x, y) => x.id - y.id);
  return merged;
}

/**
 * Sends edits to `POST /api/update`, one request at a time. An edit submitted while a request
 * is in flight is merged into the pending edit (newest values win), and the pending edit goes
 * out as one request when the answer arrives: a single slider input event makes exactly one
 * request, a fast drag a few.
 *
 * Callbacks:
 * - `onFrames(buffer, t0, sentAt)`: the accepted edit's new frames (ArrayBuffer), the earliest
 *   `event.timeStamp` among the input events that the request carried (for the latency) and
 *   when the request went out (`performance.now()`);
 * - `onRejected(error, notes)`: a WireError (422 with the server's text, another status, or
 *   a network failure) and the notes submitted with the edits the request carried; the
 *   server kept its previous state (or cannot be reached);
 * - `onIdle()`: nothing in flight and nothing pending any more.
 */
class UpdateQueue {
  constructor({ url = '/api/update', onFrames, onRejected, onIdle }) {
    this.url = url;
    this.onFrames = onFrames;
    this.onRejected = onRejected;
    this.onIdle = onIdle ?? (() => {});
    this.pending = null; // the merged edit waiting for the request in flight
    this.pendingT0 = null; // earliest input-event time among the pending edits
    this.pendingNotes = []; // what the page noticed about the pending edits (for messages)
    this.inFlight = false;
    this.sent = 0; // requests sent
    this.sentAt = 0; // performance.now() when the last request went out
  }

  /** Whether a request is in flight or an edit is pending. */
  get busy() {
    return this.inFlight || this.pending !== null;
  }

  /**
   * Queues one edit; `t0` is the triggering input event's `timeStamp`; `note`, if any, is
   * handed back with a rejection (e.g. which box held text that is not a number).
   */
  submit(edit, t0 = performance.now(), note = null) {
    this.pending = this.pending ? mergeEdits(this.pending, edit) : mergeEdits({}, edit);
    this.pendingT0 = this.pendingT0 === null ? t0 : Math.min(this.pendingT0, t0);
    if (note) this.pendingNotes.push(note);
    if (!this.inFlight) this.sendPending();
  }

  /** Sends the pending edit, then whatever became pending meanwhile, until none is left. */
  async sendPending() {
    while (this.pending !== null) {
      const edit = this.pending;
      const t0 = this.pendingT0;
      const notes = this.pendingNotes;
      this.pending = null;
      this.pendingT0 = null;
      this.pendingNotes = [];
      this.inFlight = true;
      this.sent += 1;
      const sentAt = performance.now();
      this.sentAt = sentAt;
      try {
        const response = await fetchOrExplain(this.url, {
          method: 'POST',
          headers: { 'Content-Type': 'application/json' },
          body: JSON.stringify(edit),
        });
        if (!response.ok) throw await explainBadAnswer(this.url, response);
        const buffer = await response.arrayBuffer();
        this.inFlight = false;
        this.onFrames(buffer, t0, sentAt);
      } catch (error) {
        this.inFlight = false;
        this.onRejected(error instanceof WireError ? error : new WireError(String(error)), notes);
      }
    }
    this.onIdle();
  }
}

// =============================================================================================
// The three.js view
// =============================================================================================

/** The view's background colour (sRGB bytes); tests tell the mesh from it. */
const BACKGROUND = [0xdf, 0xe4, 0xea];
const BACKGROUND_HEX = 0xdfe4ea;
/** The surface's colour: an orange well apart from the grey-blue background. */
const SURFACE_HEX = 0xe0803a;
/** The rods' colour. */
const ROD_HEX = 0x2f6db5;

/**
 * Finds the frame interval holding time `t`: returns `[f, u]` with the value at `t` equal to
 * `(1 − u)·frame f + u·frame f+1` (u in [0, 1]; `f + 1` exists unless there is one frame).
 */
function locateTime(times, t) {
  const last = times.length - 1;
  if (last <= 0 || t <= times[0]) return [0, 0];
  if (t >= times[last]) return [Math.max(0, last - 1), last > 0 ? 1 : 0];
  let lo = 0;
  let hi = last; // times[lo] <= t < times[hi]
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid;
    else hi = mid;
  }
  const span = times[hi] - times[lo];
  return [lo, span > 0 ? (t - times[lo]) / span : 0];
}

/** Writes into `out` the values of the frames at time `t`, interpolated linearly. */
function interpolateFrame(frames, t, out) {
  const { times, values, width } = frames;
  const [f, u] = locateTime(times, t);
  const a = f * width;
  if (u === 0 || frames.frameCount === 1) {
    for (let j = 0; j < width; j++) out[j] = values[a + j];
  } else {
    const b = a + width;
    for (let j = 0; j < width; j++) out[j] = values[a + j] + u * (values[b + j] - values[a + j]);
  }
  return out;
}

/** The WebGL renderer's name (the unmasked one where the browser tells it). */
function rendererName(gl) {
  const info = gl.getExtension('WEBGL_debug_renderer_info');
  return String(gl.getParameter(info ? info.UNMASKED_RENDERER_WEBGL : gl.RENDERER));
}

/**
 * The three.js view in `container` (a canvas is appended to it).
 *
 * Where x = base + Σ_k w_k T_k is formed (`morph`): `"gpu"` — three.js morph targets, the
 * targets in a texture read by the vertex shader; `"cpu"` — in JavaScript, the positions
 * uploaded per frame; `"auto"` (the default) — the GPU, except on a software renderer
 * (SwiftShader, llvmpipe), where the vertex shader's K texture reads per vertex cost far more
 * than the CPU's K multiply-adds (28k vertices × 90 targets: ~150 ms a frame against ~15).
 */
class View {
  constructor(container, { morph = 'auto' } = {}) {
    this.container = container;
    this.morphMode = morph;
    this.renderer = new THREE.WebGLRenderer({ antialias: false, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    container.appendChild(this.renderer.domElement);
    this.gl = this.renderer.getContext();
    this.pixel = new Uint8Array(4);
    this.rendererName = rendererName(this.gl);
    this.software = /swiftshader|llvmpipe|softpipe|software/i.test(this.rendererName);

    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(BACKGROUND_HEX);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x6a6258, 1.6));
    this.sun = new THREE.DirectionalLight(0xffffff, 2.2);
    this.scene.add(this.sun, this.sun.target);

    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 100);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.addEventListener('change', () => this.onCameraChange());

    this.onCameraChange = () => {};
    this.object = null; // what is drawn: a Mesh, or a Group of tubes and balls
    this.frames = null;
    this.scratch = null; // one frame's interpolated values

    this.resize();
    new ResizeObserver(() => {
      this.resize();
      this.onCameraChange();
    }).observe(container);
  }

  /** Fits the canvas to its container and the camera's aspect to the canvas. */
  resize() {
    const width = Math.max(1, this.container.clientWidth);
    const height = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(width, height);
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
  }

  /**
   * Builds what is drawn from the mesh (`parseMesh`) and the scene description
   * (`GET /api/scene`: `drawing`, `representation`, `bounds`), and frames the camera.
   */
  setMesh(mesh, info) {
    this.mesh = mesh;
    this.info = info;
    this.segments = info.drawing === 'segments';
    this.usesTargets = info.representation === 'targets' && mesh.targetCount > 0;
    const gpu = this.morphMode === 'gpu' || (this.morphMode !== 'cpu' && !this.software);
    this.morphOnGpu = this.usesTargets && !this.segments && gpu;
    this.frameCamera(info.bounds);
    if (this.object) this.scene.remove(this.object);
    this.object = this.segments ? this.buildRods() : this.buildSurface();
    this.scene.add(this.object);
  }

  /** The surface as a Mesh: with morph targets when they are formed on the GPU. */
  buildSurface() {
    const { base, index, targets, targetCount, vertexCount } = this.mesh;
    const geometry = new THREE.BufferGeometry();
    const position = new THREE.BufferAttribute(new Float32Array(base), 3);
    if (!this.morphOnGpu) position.setUsage(THREE.DynamicDrawUsage);
    geometry.setAttribute('position', position);
    geometry.setIndex(new THREE.BufferAttribute(index, 1));
    if (this.morphOnGpu) {
      const morphs = [];
      for (let k = 0; k < targetCount; k++) {
        const slice = targets.subarray(k * vertexCount * 3, (k + 1) * vertexCount * 3);
        morphs.push(new THREE.BufferAttribute(slice, 3));
      }
      geometry.morphAttributes.position = morphs;
      geometry.morphTargetsRelative = true;
    }
    // flatShading derives the normal per pixel from the deformed positions, so the shading
    // follows the animation without morph normals.
    const material = new THREE.MeshLambertMaterial({
      color: SURFACE_HEX,
      flatShading: true,
      side: THREE.DoubleSide,
    });
    const surface = new THREE.Mesh(geometry, material);
    surface.frustumCulled = false; // the bounding sphere is the rest pose's, not the motion's
    this.positions = position; // updated per frame unless morphed on the GPU
    return surface;
  }

  /** Segments as tubes (instanced cylinders), a ball at each vertex and a thin line. */
  buildRods() {
    const { vertexCount, elementCount, index } = this.mesh;
    const group = new THREE.Group();
    const radius = this.radius * 0.045;
    const material = new THREE.MeshStandardMaterial({ color: ROD_HEX, roughness: 0.5 });
    const tube = new THREE.CylinderGeometry(radius, radius, 1, 16, 1, true);
    tube.translate(0, 0.5, 0); // from y = 0 to y = 1: stretched and turned onto each segment
    this.tubes = new THREE.InstancedMesh(tube, material, Math.max(1, elementCount));
    this.balls = new THREE.InstancedMesh(
      new THREE.SphereGeometry(radius * 1.7, 20, 12),
      material,
      Math.max(1, vertexCount),
    );
    const lineGeometry = new THREE.BufferGeometry();
    this.positions = new THREE.BufferAttribute(new Float32Array(this.mesh.base), 3);
    this.positions.setUsage(THREE.DynamicDrawUsage);
    lineGeometry.setAttribute('position', this.positions);
    lineGeometry.setIndex(new THREE.BufferAttribute(index, 1));
    const lines = new THREE.LineSegments(lineGeometry, new THREE.LineBasicMaterial({ color: 0x1b3150 }));
    for (const part of [this.tubes, this.balls, lines]) {
      part.frustumCulled = false;
      group.add(part);
    }
    this.placeRods(this.mesh.base);
    return group;
  }

  /** Turns the tubes onto the segments and moves the balls to the vertices of `x` (N*3). */
  placeRods(x) {
    const { vertexCount, elementCount, index } = this.mesh;
    const matrix = new THREE.Matrix4();
    const a = new THREE.Vector3();
    const b = new THREE.Vector3();
    const up = new THREE.Vector3(0, 1, 0);
    const turn = new THREE.Quaternion();
    const stretch = new THREE.Vector3();
    for (let e = 0; e < elementCount; e++) {
      a.fromArray(x, index[2 * e] * 3);
      b.fromArray(x, index[2 * e + 1] * 3);
      const direction = b.clone().sub(a);
      const length = direction.length();
      turn.setFromUnitVectors(up, length > 0 ? direction.divideScalar(length) : up);
      stretch.set(1, Math.max(length, 1e-9), 1);
      this.tubes.setMatrixAt(e, matrix.compose(a, turn, stretch));
    }
    const unit = new THREE.Vector3(1, 1, 1);
    const still = new THREE.Quaternion();
    for (let i = 0; i < vertexCount; i++) {
      this.balls.setMatrixAt(i, matrix.compose(a.fromArray(x, i * 3), still, unit));
    }
    this.tubes.instanceMatrix.needsUpdate = true;
    this.balls.instanceMatrix.needsUpdate = true;
    this.positions.array.set(x);
    this.positions.needsUpdate = true;
  }

  /** Puts the camera in front of the box `bounds` ({min, max}), seeing all of it. */
  frameCamera(bounds) {
    const min = new THREE.Vector3(...bounds.min);
    const max = new THREE.Vector3(...bounds.max);
    const center = min.clone().add(max).multiplyScalar(0.5);
    this.radius = Math.max(max.clone().sub(min).length() / 2, 1e-6);
    const halfFov = THREE.MathUtils.degToRad(this.camera.fov / 2);
    const fit = Math.min(halfFov, Math.atan(Math.tan(halfFov) * this.camera.aspect));
    const distance = (this.radius / Math.sin(fit)) * 1.02;
    // From the front (+z), a little above and to the right; from the side (+x) when the
    // motion runs along z (a walk towards the camera would show little).
    const size = max.clone().sub(min);
    const direction = (size.z > 1.2 * size.x
      ? new THREE.Vector3(1, 0.35, 0.45)
      : new THREE.Vector3(0.7, 0.45, 1)).normalize();
    this.camera.position.copy(center).addScaledVector(direction, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 10;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(center);
    this.controls.update();
    this.sun.position.copy(center).add(new THREE.Vector3(0.6, 1.2, 0.9).multiplyScalar(distance));
    this.sun.target.position.copy(center);
  }

  /** Uses new frames (`parseFrames`); the next `showTime` draws from them. */
  setFrames(frames) {
    const expected = this.usesTargets ? this.mesh.targetCount : this.mesh.vertexCount * 3;
    if (frames.width !== expected) {
      throw new Error(`frames carry ${frames.width} values per frame, the mesh needs ${expected}`);
    }
    this.frames = frames;
    if (!this.scratch || this.scratch.length !== frames.width) {
      this.scratch = new Float32Array(frames.width);
    }
  }

  /**
   * The box holding the drawn shape at rest (`bounds`) and at up to `samples` frames spread
   * over the animation (the scene's `bounds` are the rest shape's; a walker walks out of
   * them).
   */
  motionBounds(bounds, samples = 9) {
    const min = [...bounds.min];
    const max = [...bounds.max];
    const { frameCount, width, values } = this.frames;
    const count = Math.min(samples, frameCount);
    for (let s = 0; s < count; s++) {
      const f = count === 1 ? 0 : Math.round((s * (frameCount - 1)) / (count - 1));
      const frame = values.subarray(f * width, (f + 1) * width);
      const x = this.usesTargets ? this.formPositions(frame) : frame;
      for (let j = 0; j < x.length; j++) {
        const c = j % 3;
        if (x[j] < min[c]) min[c] = x[j];
        if (x[j] > max[c]) max[c] = x[j];
      }
    }
    return { min, max };
  }

  /** Poses the drawn object at time `t` of the current frames. */
  showTime(t) {
    if (!this.frames || !this.object) return;
    const values = interpolateFrame(this.frames, t, this.scratch);
    if (this.morphOnGpu) {
      const influences = this.object.morphTargetInfluences;
      for (let k = 0; k < values.length; k++) influences[k] = values[k];
    } else if (this.segments) {
      this.placeRods(this.usesTargets ? this.formPositions(values) : values);
    } else {
      if (this.usesTargets) this.formPositions(values, this.positions.array);
      else this.positions.array.set(values);
      this.positions.needsUpdate = true;
    }
  }

  /**
   * x = base + Σ_k w_k T_k on the CPU, into `out` (a scratch array when not given). Four
   * targets per pass over x: the targets (K·N·3 floats) are streamed once, x a quarter as often.
   */
  formPositions(weights, out) {
    const { base, targets, vertexCount } = this.mesh;
    const n = vertexCount * 3;
    const x = out ?? (this.formed ??= new Float32Array(n));
    x.set(base);
    const K = weights.length;
    let k = 0;
    for (; k + 4 <= K; k += 4) {
      const [w0, w1, w2, w3] = [weights[k], weights[k + 1], weights[k + 2], weights[k + 3]];
      if (w0 === 0 && w1 === 0 && w2 === 0 && w3 === 0) continue;
      const o0 = k * n;
      const o1 = o0 + n;
      const o2 = o1 + n;
      const o3 = o2 + n;
      for (let j = 0; j < n; j++) {
        x[j] += w0 * targets[o0 + j] + w1 * targets[o1 + j] + w2 * targets[o2 + j] + w3 * targets[o3 + j];
      }
    }
    for (; k < K; k++) {
      const w = weights[k];
      if (w === 0) continue;
      const offset = k * n;
      for (let j = 0; j < n; j++) x[j] += w * targets[offset + j];
    }
    return x;
  }

  /** Draws the scene. */
  render() {
    this.renderer.render(this.scene, this.camera);
  }

  /** Waits for the GPU (SwiftShader) to finish the last draw: a 1×1 readPixels. */
  finish() {
    const gl = this.gl;
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, this.pixel);
  }
}

// =============================================================================================
// The page: preprocess progress, loading, playback, the controls, the timeline and the hooks
// =============================================================================================

const $ = (selector) => document.querySelector(selector);

/** How often the status is polled while the server preprocesses, and when idle (ms). */
const PROGRESS_POLL_MS = 300;
const IDLE_POLL_MS = 2000;
/** Keyframe times are kept on a millisecond grid, at least this far from their neighbours. */
const TIME_GRID = 1e-3;
const MIN_KEYFRAME_GAP = 0.01;
/** Playback holds its frame at most this long for the answer of an edit (ms). */
const HOLD_FOR_ANSWER_MS = 150;

/** Everything the page knows. */
const app = {
  view: null,
  scene: null, // GET /api/scene
  mesh: null, // parseMesh
  frames: null, // parseFrames, the frames in use
  keyframes: [], // the scene's keyframes, times and weights as last set by the user
  axis: { start: 0, end: 1 }, // the timeline's time range (the scene's at load)
  time: 0,
  playing: true,
  lastTick: null,
  renderRequested: false,
  pendingLatency: null, // {serial, t0}: record the latency once this serial is drawn
  renderTimes: [], // performance.now() of the frames drawn during the last second of playback
  errorKind: null, // 'edit' | 'network' | 'load': what the message in #error is about
  queue: null,
  scrubbing: false,
};

/**
 * The test and bench hooks (`window.modalEditor`). Names are kept stable: the browser tests
 * and `cargo xtask bench editor` read them.
 */
const hooks = {
  ready: false, // the mesh was drawn at least once
  state: 'connecting', // the server's state (/api/status), or 'connecting' / 'unreachable'
  serial: -1, // serial S of the frames in use
  drawnSerial: -1, // serial of the frames of the last frame drawn
  updatesSent: 0, // POST /api/update requests sent
  lastLatencyMs: null, // input event → first frame drawn with the new frames
  latencies: [],
  latencyParts: [], // per edit, ms from the input event: {sent, answered, rendered, finished}
  fps: 0, // frames drawn per second over the last second of playback
  framesRendered: 0, // frames drawn since load
  framesChecksum: null, // checksumOf(the frames' values): changes when the frames change
  error: null, // the text in #error, or null
  get playing() {
    return app.playing;
  },
  get time() {
    return app.time; // the time shown (s)
  },
  background: BACKGROUND, // the view's background colour, sRGB bytes
  morph: null, // where x = base + Σ w_k T_k is formed: 'gpu', 'cpu', or 'none' (positions)
  renderer: null, // the WebGL renderer's name
  setTime(t) {
    pausePlayback();
    seekTo(Number(t));
    drawFrame();
  },
  play: () => startPlayback(),
  pause: () => pausePlayback(),
};
window.modalEditor = hooks;

// ---------------------------------------------------------------------------------------------
// Messages
// ---------------------------------------------------------------------------------------------

/** Shows `message` in #error; `kind` says what clears it. */
function showError(message, kind) {
  const box = $('#error');
  box.textContent = message;
  box.hidden = false;
  hooks.error = message;
  app.errorKind = kind;
}

/** Hides #error if it is about one of `kinds` (all kinds when not given). */
function clearError(kinds) {
  if (app.errorKind === null || (kinds && !kinds.includes(app.errorKind))) return;
  const box = $('#error');
  box.textContent = '';
  box.hidden = true;
  hooks.error = null;
  app.errorKind = null;
}

/** The message for an edit the server did not apply. */
function explainRejectedEdit(error) {
  if (error.status === 422) {
    const text = (error.serverText || error.message).replace(/\.$/, '');
    return `The server rejected the edit: ${text}. It kept the previous animation.`;
  }
  if (error.network) {
    return `Server not reachable: the edit was not applied (${error.detail}). ` +
      'The page keeps showing the previous animation.';
  }
  return `The edit failed: ${error.message}. The server kept the previous animation.`;
}

// ---------------------------------------------------------------------------------------------
// Status: preprocess progress, then a poll every 2 s so a server that went away is noticed
// ---------------------------------------------------------------------------------------------

const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** Shows the preprocess state in #progress. */
function showProgress(status) {
  const box = $('#progress');
  const text = box.querySelector('.progress-text');
  const bar = box.querySelector('progress');
  const seconds = Number.isFinite(status.seconds) ? ` — ${status.seconds.toFixed(1)} s` : '';
  if (status.state === 'preprocessing') {
    const total = Number(status.total) || 0;
    const done = Number(status.done) || 0;
    const count = total > 0 ? ` ${done}/${total}` : '';
    text.textContent = `Preprocessing: ${status.stage ?? '…'}${count}${seconds}`;
    if (total > 0) {
      bar.max = total;
      bar.value = done;
    } else {
      bar.removeAttribute('value'); // indeterminate
    }
  } else if (status.state === 'ready') {
    text.textContent = `Preprocess done${seconds}. Loading the mesh…`;
    bar.max = 1;
    bar.value = 1;
  } else if (status.state === 'failed') {
    text.textContent = `The preprocess failed: ${status.error ?? 'no reason given'}`;
    box.classList.add('failed');
  }
}

/** Polls /api/status until the preprocess is over; returns the last status. */
async function waitForPreprocess() {
  for (;;) {
    let status;
    try {
      status = await fetchJson('/api/status');
    } catch (error) {
      hooks.state = 'unreachable';
      showError(`Server not reachable (${error.detail ?? error.message}). ` +
        'Is modal serve still running?', 'network');
      await sleep(1000);
      continue;
    }
    clearError(['network']);
    hooks.state = status.state;
    showProgress(status);
    if (status.state === 'ready') return status;
    if (status.state === 'failed') {
      showError(`The preprocess failed: ${status.error ?? 'no reason given'}`, 'load');
      return status;
    }
    await sleep(PROGRESS_POLL_MS);
  }
}

/** Polls /api/status every 2 s while no edit is in flight; shows a vanished server. */
async function pollStatusWhenIdle() {
  for (;;) {
    await sleep(IDLE_POLL_MS);
    if (app.queue.busy) continue;
    try {
      const status = await fetchJson('/api/status');
      hooks.state = status.state;
      clearError(['network']);
      showStatusLine(status);
    } catch (error) {
      hooks.state = 'unreachable';
      showError(`Server not reachable (${error.detail ?? error.message}). ` +
        'Is modal serve still running? Edits cannot be applied until it answers again.', 'network');
    }
  }
}

/** The line under the panel: server state, edits, last latency, playback rate. */
function showStatusLine(status) {
  if (status) app.lastStatus = status;
  const s = app.lastStatus ?? {};
  const parts = [`server ${s.state ?? hooks.state}`];
  if (Number.isFinite(s.seconds)) parts.push(`preprocess ${s.seconds.toFixed(1)} s`);
  if (Number.isFinite(s.updates)) {
    parts.push(`${s.updates} update${s.updates === 1 ? '' : 's'}` +
      (s.rejected ? ` (${s.rejected} rejected)` : ''));
  }
  if (hooks.lastLatencyMs !== null) parts.push(`last edit ${hooks.lastLatencyMs.toFixed(0)} ms`);
  if (app.playing && hooks.fps > 0) parts.push(`${hooks.fps} fps`);
  $('#status').textContent = parts.join(' · ');
}

// ---------------------------------------------------------------------------------------------
// Loading
// ---------------------------------------------------------------------------------------------

/** Fetches the scene, the mesh and the frames, builds the view and the controls, draws. */
async function loadScene() {
  const [scene, meshBuffer, framesBuffer] = await Promise.all([
    fetchJson('/api/scene'),
    fetchBinary('/api/mesh'),
    fetchBinary('/api/frames'),
  ]);
  app.scene = scene;
  app.mesh = parseMesh(meshBuffer);
  app.keyframes = scene.keyframes.map((k) => ({ ...k }));
  app.axis = { start: scene.start, end: scene.end > scene.start ? scene.end : scene.start + 1 };

  const morph = new URLSearchParams(location.search).get('morph') ?? 'auto';
  app.view = new View($('#view'), { morph });
  app.view.setMesh(app.mesh, scene);
  hooks.morph = app.view.usesTargets ? (app.view.morphOnGpu ? 'gpu' : 'cpu') : 'none';
  hooks.renderer = app.view.rendererName;
  app.view.onCameraChange = requestDraw;
  useFrames(parseFrames(framesBuffer));
  app.view.frameCamera(app.view.motionBounds(scene.bounds));
  app.time = app.frames.start;

  describeScene(scene);
  bindDynamics(scene.params);
  buildKeyframePanel();
  buildTimeline();
  drawFrame();
  $('#progress').hidden = true;
}

/** Shows the scene's name and size in the header, names the downloads after it. */
function describeScene(scene) {
  const what = `${scene.body}, ${scene.method}, ${scene.vertices} vertices` +
    (scene.targets ? `, ${scene.targets} targets` : '') +
    `, ${scene.start}–${scene.end} s at ${scene.fps} fps`;
  $('#scene-name').innerHTML = '';
  const name = document.createElement('strong');
  name.textContent = scene.name;
  const details = document.createElement('span');
  details.className = 'details';
  details.textContent = what;
  $('#scene-name').append(name, ' ', details);
  document.title = `${scene.name} — modal serve`;
  const stem = String(scene.name).replace(/\.json$/i, '');
  $('#download-glb').setAttribute('download', `${stem}.glb`);
  $('#download-scene').setAttribute('download', `${stem}_edited.json`);
}

/** Makes `frames` the frames in use (at load and after every accepted edit). */
function useFrames(frames) {
  app.view.setFrames(frames);
  app.frames = frames;
  hooks.serial = frames.serial;
  hooks.framesChecksum = frames.checksum;
  const slider = $('#time');
  slider.min = String(frames.start);
  slider.max = String(frames.end);
  if (app.time < frames.start || app.time > frames.end) app.time = frames.start;
}

// ---------------------------------------------------------------------------------------------
// Playback and drawing
// ---------------------------------------------------------------------------------------------

/** Asks for a draw at the next animation frame. */
function requestDraw() {
  app.renderRequested = true;
}

/** The animation-frame loop: advances the time while playing, draws when needed. */
function tick(now) {
  requestAnimationFrame(tick);
  if (app.lastTick !== null && app.playing && app.frames) {
    advanceTime((now - app.lastTick) / 1000);
    app.renderRequested = true;
  }
  app.lastTick = now;
  if (app.renderRequested && !holdingForAnswer(now)) drawFrame();
}

/**
 * Whether playback holds its frame for the answer of an edit: while a request is in flight,
 * for at most HOLD_FOR_ANSWER_MS. The frames it would draw are about to be replaced, and on a
 * software GPU each one queued delays the first frame of the new animation by a frame's time.
 */
function holdingForAnswer(now) {
  return app.queue.inFlight && now - app.queue.sentAt < HOLD_FOR_ANSWER_MS;
}

/** Moves the time on by `dt` seconds, looping over the animation. */
function advanceTime(dt) {
  const { start, end } = app.frames;
  const length = end - start;
  if (length <= 0) return;
  app.time = start + ((((app.time - start + dt) % length) + length) % length);
}

/** Sets the time (clamped to the animation). */
function seekTo(t) {
  const { start, end } = app.frames ?? { start: 0, end: 0 };
  app.time = Math.min(end, Math.max(start, Number.isFinite(t) ? t : start));
  showTimeInControls();
  requestDraw();
}

/** Draws the view at the current time; records the latency of a pending edit. */
function drawFrame() {
  if (!app.view || !app.frames) return;
  app.renderRequested = false;
  app.view.showTime(app.time);
  app.view.render();
  const now = performance.now();
  hooks.drawnSerial = app.frames.serial;
  hooks.framesRendered += 1;
  hooks.ready = true;
  if (app.pendingLatency && app.frames.serial >= app.pendingLatency.serial) {
    const pending = app.pendingLatency;
    app.view.finish(); // the frame is really drawn (SwiftShader works asynchronously)
    const finished = performance.now();
    const latency = finished - pending.t0;
    app.pendingLatency = null;
    hooks.lastLatencyMs = latency;
    hooks.latencies.push(latency);
    hooks.latencyParts.push({
      sent: pending.sentAt - pending.t0, // input event → request out (waits for one in flight)
      answered: pending.answeredAt - pending.t0, // → the new frames in the page
      rendered: now - pending.t0, // → render() returned
      finished: latency, // → the GPU done (readPixels)
    });
    showStatusLine();
  }
  if (app.playing) countPlaybackFrame(now);
  showTimeInControls();
}

/** Keeps the frames-per-second of playback over the last second. */
function countPlaybackFrame(now) {
  app.renderTimes.push(now);
  while (app.renderTimes.length && app.renderTimes[0] <= now - 1000) app.renderTimes.shift();
  const fps = app.renderTimes.length;
  if (fps !== hooks.fps && (hooks.framesRendered % 30 === 0)) showStatusLine();
  hooks.fps = fps;
}

/** Shows the current time on the scrubber, its label and the timeline's playhead. */
function showTimeInControls() {
  if (!app.scrubbing) $('#time').value = String(app.time);
  $('#time-value').textContent = `${app.time.toFixed(3)} s`;
  const playhead = $('#timeline .playhead');
  if (playhead) playhead.style.left = `${timelinePercent(app.time)}%`;
}

function startPlayback() {
  app.playing = true;
  app.renderTimes = [];
  const button = $('#play');
  button.textContent = 'Pause';
  button.setAttribute('aria-pressed', 'true');
  requestDraw();
}

function pausePlayback() {
  app.playing = false;
  const button = $('#play');
  button.textContent = 'Play';
  button.setAttribute('aria-pressed', 'false');
  if (app.view) showStatusLine();
}

/** The play/pause button and the time scrubber. */
function bindTransport() {
  $('#play').addEventListener('click', () => (app.playing ? pausePlayback() : startPlayback()));
  const slider = $('#time');
  slider.addEventListener('pointerdown', () => (app.scrubbing = true));
  slider.addEventListener('pointerup', () => (app.scrubbing = false));
  slider.addEventListener('input', () => {
    pausePlayback();
    seekTo(Number(slider.value));
  });
  window.addEventListener('keydown', (event) => {
    if (event.code === 'Space' && event.target === document.body) {
      event.preventDefault();
      $('#play').click();
    }
  });
}

// ---------------------------------------------------------------------------------------------
// Edits
// ---------------------------------------------------------------------------------------------

/**
 * Sends one edit (only the changed parameters); `t0` = the input event's timeStamp; `note`
 * is added to the message if the server rejects it.
 */
function sendEdit(edit, t0, note = null) {
  app.queue.submit(edit, t0, note);
  hooks.updatesSent = app.queue.sent;
}

/** The new frames of an accepted edit: used at once, and drawn at once. */
function acceptFrames(buffer, t0, sentAt) {
  const answeredAt = performance.now();
  hooks.updatesSent = app.queue.sent;
  let frames;
  try {
    frames = parseFrames(buffer);
    useFrames(frames);
  } catch (error) {
    showError(`The server's answer could not be used: ${error.message}`, 'edit');
    return;
  }
  clearError();
  app.pendingLatency = { serial: frames.serial, t0, sentAt, answeredAt };
  drawFrame();
}

/** An edit the server did not apply: the controls stay where the user put them. */
function rejectEdit(error, notes = []) {
  hooks.updatesSent = app.queue.sent;
  const noticed = notes.length && !error.network ? ` (${notes.join('; ')})` : '';
  showError(explainRejectedEdit(error) + noticed, error.network ? 'network' : 'edit');
}

/**
 * Formats a parameter value for its text box: 3 significant digits on a log scale, else to
 * the slider's step.
 */
function formatValue(value, { log, digits }) {
  if (!Number.isFinite(value)) return String(value);
  return String(log ? Number(value.toPrecision(3)) : Number(value.toFixed(digits)));
}

/**
 * Binds a slider and its text box to one parameter. The slider sends on `input` (one
 * request per input event), the box on `change` (Enter or leaving it). On a log scale the
 * slider's value is log10 of the parameter. The box sends what was typed, even a value the
 * server will reject (it says why; the page does not guess the rules).
 */
function bindValueControl(slider, box, { initial, log = false, digits = 3, send, name }) {
  const options = { log, digits };
  let current = initial;
  const placeSlider = (value) => {
    const min = Number(slider.min);
    const max = Number(slider.max);
    const position = log ? (value > 0 ? Math.log10(value) : min) : value;
    slider.value = String(Math.min(max, Math.max(min, Number.isFinite(position) ? position : min)));
  };
  placeSlider(initial);
  box.value = formatValue(initial, options);
  slider.addEventListener('input', (event) => {
    const raw = Number(slider.value);
    current = log ? Number((10 ** raw).toPrecision(3)) : Number(raw.toFixed(digits));
    box.value = formatValue(current, options);
    send(current, event.timeStamp);
  });
  box.addEventListener('change', (event) => {
    const text = box.value.trim();
    if (text === '') {
      box.value = formatValue(current, options);
      return;
    }
    current = Number(text); // NaN for "abc": sent as null, the server names the field
    if (Number.isFinite(current)) placeSlider(current);
    send(current, event.timeStamp, notANumber(name, box.value, current));
  });
}

/** The stiffness scale and damping controls. */
function bindDynamics(params) {
  bindValueControl($('#stiffness'), $('#stiffness-value'), {
    initial: params.stiffness_scale,
    log: true,
    name: 'the stiffness scale',
    send: (value, t0, note) => sendEdit({ stiffness_scale: value }, t0, note),
  });
  bindValueControl($('#alpha'), $('#alpha-value'), {
    initial: params.alpha,
    digits: 2,
    name: 'α',
    send: (value, t0, note) => sendEdit({ alpha: value }, t0, note),
  });
  bindValueControl($('#beta'), $('#beta-value'), {
    initial: params.beta,
    digits: 4,
    name: 'β',
    send: (value, t0, note) => sendEdit({ beta: value }, t0, note),
  });
}

/** Creates an element with a class and optional text. */
function element(tag, className, text) {
  const node = document.createElement(tag);
  if (className) node.className = className;
  if (text !== undefined) node.textContent = text;
  return node;
}

/** One card per keyframe: time, kind, the weight slider, the velocity editor. */
function buildKeyframePanel() {
  const list = $('#keyframes');
  list.innerHTML = '';
  for (const keyframe of app.keyframes) {
    const card = element('div', `keyframe kind-${keyframe.kind}`);
    card.dataset.id = String(keyframe.id);
    const title = element('button', 'keyframe-title');
    title.type = 'button';
    title.title = 'show this keyframe';
    title.append(
      element('span', 'kf-id', `#${keyframe.id}`),
      element('span', 'kf-time', `${keyframe.time.toFixed(3)} s`),
      element('span', 'kf-kind', `${keyframe.kind}, piece ${keyframe.piece}`),
    );
    title.addEventListener('click', () => hooks.setTime(keyframe.time));
    card.append(title);
    if (keyframe.kind === 'soft' || keyframe.kind === 'partial') card.append(buildWeightRow(keyframe));
    card.append(buildVelocityRow(keyframe));
    list.append(card);
  }
}

/** A soft (or partial) keyframe's weight: a log slider and its box. */
function buildWeightRow(keyframe) {
  const row = element('label', 'param weight-row');
  const weight = Number(keyframe.weight ?? 1);
  const low = Math.min(-2, Math.floor(Math.log10(Math.max(weight, 1e-12))));
  const high = Math.max(4, Math.ceil(Math.log10(Math.max(weight, 1e-12))));
  const slider = element('input', 'weight');
  Object.assign(slider, { type: 'range', min: String(low), max: String(high), step: '0.01' });
  slider.dataset.id = String(keyframe.id);
  slider.setAttribute('aria-label', `weight of keyframe ${keyframe.id} (log scale)`);
  const box = element('input', 'value-box weight-value');
  Object.assign(box, { type: 'text', inputMode: 'decimal' });
  box.dataset.id = String(keyframe.id);
  box.setAttribute('aria-label', `weight of keyframe ${keyframe.id}`);
  row.append(element('span', 'name', 'weight'), slider, box);
  bindValueControl(slider, box, {
    initial: weight,
    log: true,
    name: `the weight of keyframe ${keyframe.id}`,
    send: (value, t0, note) => {
      keyframe.weight = value;
      sendEdit({ keyframes: [{ id: keyframe.id, weight: value }] }, t0, note);
    },
  });
  return row;
}

/**
 * A note for the error message when `text`, typed as `what`, gives a value JSON cannot carry
 * (`abc` → NaN, `1e999` → Infinity: both go out as null); null otherwise.
 */
function notANumber(what, text, value) {
  if (value === null || Number.isFinite(value)) return null;
  return `${what}: "${text.trim()}" is not a finite number`;
}

/** Parses a velocity component: null for an empty box, NaN for text that is not a number. */
function parseComponent(text) {
  const trimmed = text.trim();
  return trimmed === '' ? null : Number(trimmed);
}

/** Describes a keyframe's velocity as the scene has it (`GET /api/scene`). */
function describeVelocity(velocity) {
  if (velocity === 'field') return 'a per-vertex field from the scene file';
  if (velocity && Array.isArray(velocity.uniform)) {
    const where = velocity.vertices === null || velocity.vertices === undefined
      ? 'on all vertices'
      : `on ${velocity.vertices} vertices`;
    return `[${velocity.uniform.join(', ')}] ${where}`;
  }
  return 'none';
}

/**
 * A keyframe's boundary velocity: one box per coordinate of a point (`point_dim`, 3 for
 * meshes; empty boxes = no velocity) and a clear button. `velocity_editable` says how:
 * `"any"` (full spaces; `true` in the first protocol draft), `"scale"` (a reduced space holds
 * only the scene's direction: multiples of it, not another direction, zero or none — the
 * server rejects those and says why; no clear button), or null (a field from a file, an
 * acceleration end condition: shown, not editable).
 */
function buildVelocityRow(keyframe) {
  const row = element('div', 'velocity-row');
  const velocity = keyframe.velocity;
  const mode = keyframe.velocity_editable === true ? 'any' : keyframe.velocity_editable;
  if (!mode) {
    row.append(element('span', 'name', 'velocity'),
      element('span', 'hint', `${describeVelocity(velocity)} (not editable here)`));
    return row;
  }
  const dim = Math.max(1, Number(app.scene.point_dim ?? 3));
  const axisName = (axis) => (dim <= 3 ? 'xyz'[axis] : `v${axis}`);
  const uniform = velocity && Array.isArray(velocity.uniform) ? velocity.uniform : null;
  const boxes = Array.from({ length: dim }, (_, axis) => {
    const box = element('input', 'velocity');
    Object.assign(box, { type: 'text', inputMode: 'decimal', placeholder: axisName(axis) });
    box.dataset.id = String(keyframe.id);
    box.dataset.axis = String(axis);
    box.setAttribute('aria-label', `velocity ${axisName(axis)} of keyframe ${keyframe.id}`);
    box.value = uniform && uniform[axis] !== undefined ? String(uniform[axis]) : '';
    return box;
  });
  const where = uniform
    ? (velocity.vertices === null || velocity.vertices === undefined
      ? 'on all vertices'
      : `on ${velocity.vertices} vertices`)
    : 'none: empty boxes = no velocity';
  const hint = element('span', 'hint velocity-hint',
    mode === 'scale' ? `${where}; only multiples of this direction (reduced space)` : where);
  const clear = element('button', 'clear-velocity small', 'clear');
  clear.type = 'button';
  clear.dataset.id = String(keyframe.id);
  const sendVelocity = (event) => {
    const parts = boxes.map((box) => parseComponent(box.value));
    let value;
    if (parts.every((p) => p === null)) value = null;
    else value = parts.map((p) => (p === null ? 0 : p)); // NaN, ±Infinity: the server says why
    const notes = boxes
      .map((box, axis) => notANumber(`velocity ${axisName(axis)} of keyframe ${keyframe.id}`, box.value, parts[axis]))
      .filter(Boolean);
    sendEdit({ keyframes: [{ id: keyframe.id, velocity: value }] }, event.timeStamp,
      notes.length ? notes.join('; ') : null);
  };
  for (const box of boxes) box.addEventListener('change', sendVelocity);
  clear.addEventListener('click', (event) => {
    for (const box of boxes) box.value = '';
    sendVelocity(event);
  });
  const inputs = element('div', 'velocity-inputs');
  inputs.style.gridTemplateColumns = `repeat(${dim}, 1fr) auto`;
  inputs.append(...boxes);
  if (mode !== 'scale') inputs.append(clear);
  row.append(element('span', 'name', 'velocity'), inputs, hint);
  return row;
}

// ---------------------------------------------------------------------------------------------
// The timeline: one marker per keyframe, dragged to new times
// ---------------------------------------------------------------------------------------------

/** Where time `t` is on the timeline, in percent of its width. */
function timelinePercent(t) {
  const { start, end } = app.axis;
  return ((t - start) / (end - start)) * 100;
}

/** The time under the pointer's x, in the timeline's range. */
function timeAtClientX(x) {
  const track = $('#timeline .track').getBoundingClientRect();
  const u = (x - track.left) / Math.max(1, track.width);
  return app.axis.start + u * (app.axis.end - app.axis.start);
}

/** Builds the markers and the axis labels. */
function buildTimeline() {
  const timeline = $('#timeline');
  for (const old of timeline.querySelectorAll('.marker')) old.remove();
  timeline.querySelector('.axis-start').textContent = `${app.axis.start.toFixed(2)} s`;
  timeline.querySelector('.axis-end').textContent = `${app.axis.end.toFixed(2)} s`;
  for (const keyframe of app.keyframes) {
    const marker = element('div', `marker kind-${keyframe.kind}`);
    marker.dataset.id = String(keyframe.id);
    marker.append(element('span', 'marker-label'));
    timeline.append(marker);
    placeMarker(marker, keyframe.time);
    bindMarkerDrag(marker, keyframe);
  }
  // A click on the track (not on a marker) moves the time there.
  timeline.querySelector('.track').addEventListener('pointerdown', (event) => {
    hooks.setTime(timeAtClientX(event.clientX));
  });
}

/** Puts a marker at time `t` and shows the time on it. */
function placeMarker(marker, t) {
  marker.style.left = `${timelinePercent(t)}%`;
  marker.dataset.time = String(t);
  const id = marker.dataset.id;
  marker.querySelector('.marker-label').textContent = `#${id} ${t.toFixed(3)}`;
  marker.title = `keyframe ${id} at ${t.toFixed(3)} s (drag to move)`;
}

/** The times keyframe `id` may take: strictly between its neighbours, on the ms grid. */
function allowedTimes(id) {
  const previous = app.keyframes[id - 1];
  const next = app.keyframes[id + 1];
  const low = previous ? previous.time + MIN_KEYFRAME_GAP : app.axis.start;
  const high = next ? next.time - MIN_KEYFRAME_GAP : app.axis.end;
  return [Math.ceil(low / TIME_GRID - 1e-9) * TIME_GRID, Math.floor(high / TIME_GRID + 1e-9) * TIME_GRID];
}

/** Rounds to the ms grid (as a short decimal, so it reads back exactly). */
const onGrid = (t) => Number((Math.round(t / TIME_GRID) * TIME_GRID).toFixed(3));

/** Dragging a marker with the pointer; on release one update with the new time. */
function bindMarkerDrag(marker, keyframe) {
  marker.addEventListener('pointerdown', (down) => {
    if (down.button !== 0) return;
    down.preventDefault();
    down.stopPropagation();
    marker.setPointerCapture(down.pointerId);
    marker.classList.add('dragging');
    const original = keyframe.time;
    const [low, high] = allowedTimes(keyframe.id);
    const grabOffset = down.clientX - marker.getBoundingClientRect().left - marker.offsetWidth / 2;
    let time = original;
    let moved = false; // a press without a drag (under 3 px) changes nothing
    const move = (event) => {
      if (Math.abs(event.clientX - down.clientX) >= 3) moved = true;
      if (!moved) return;
      const wanted = timeAtClientX(event.clientX - grabOffset);
      time = Number(Math.min(high, Math.max(low, onGrid(wanted))).toFixed(3));
      placeMarker(marker, time);
    };
    const finish = (event, keep) => {
      marker.removeEventListener('pointermove', move);
      marker.removeEventListener('pointerup', release);
      marker.removeEventListener('pointercancel', cancel);
      marker.classList.remove('dragging');
      if (marker.hasPointerCapture(event.pointerId)) marker.releasePointerCapture(event.pointerId);
      if (!keep || !moved || time === original) {
        placeMarker(marker, original);
        return;
      }
      keyframe.time = time;
      const card = document.querySelector(`.keyframe[data-id="${keyframe.id}"] .kf-time`);
      if (card) card.textContent = `${time.toFixed(3)} s`;
      sendEdit({ keyframes: [{ id: keyframe.id, time }] }, event.timeStamp);
    };
    const release = (event) => {
      move(event);
      finish(event, true);
    };
    const cancel = (event) => finish(event, false);
    marker.addEventListener('pointermove', move);
    marker.addEventListener('pointerup', release);
    marker.addEventListener('pointercancel', cancel);
  });
}

// ---------------------------------------------------------------------------------------------
// Start
// ---------------------------------------------------------------------------------------------

async function start() {
  app.queue = new UpdateQueue({ onFrames: acceptFrames, onRejected: rejectEdit });
  bindTransport();
  const status = await waitForPreprocess();
  if (status.state !== 'ready') return;
  try {
    await loadScene();
  } catch (error) {
    showError(`The scene could not be loaded: ${error.message}`, 'load');
    $('#progress .progress-text').textContent = 'The scene could not be loaded.';
    return;
  }
  showStatusLine(status);
  requestAnimationFrame(tick);
  pollStatusWhenIdle();
}

start();
