// The 3D view of a run's latest map (three.js): orbit, zoom, reset view; the
// layer's colours; the chosen target, the last action and a highlighted
// sample marked. Maps are drawn at most once per animation frame, and only
// the latest one: frames that arrive faster than the page draws are skipped.
// Drawn by WebGL when the browser has it on a GPU, else by PointSplatter
// (software WebGL is slower, and stalls the page reading its frames back).

import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { colourPoints } from './colours.js';
import { PointSplatter } from './point_splatter.js';
import { countMapDraw, pageStatus, recordCaptureToDraw, recordDrawLatency } from './state.js';

export class PointView {
  /** @param {HTMLElement} root the element the canvas fills */
  constructor(root) {
    this.root = root;
    this.frame = null;      // the frame drawn last
    this.pending = null;    // the newest frame not drawn yet
    this.layer = 'rgb';
    this.threshold = 0;
    this.highlight = null;  // supervoxel id
    this.capacity = 0;
    this.uploadedPositions = null;  // the scene positions in the GPU buffer
    this.dirty = false;
    this.viewSet = false;
    this.disposed = false;
    this.arrow = null;      // the last action's arrow: {from, to} in the map's frame
    this.renderer = null;
    if (chooseRenderer() === 'webgl') {
      try {
        this.renderer = new THREE.WebGLRenderer({ antialias: false });
      } catch (err) {
        console.warn(`WebGL failed (${err.message}): the 3D view is drawn without it`);
      }
    }
    if (!this.renderer) this.renderer = new PointSplatter();
    this.splatter = this.renderer instanceof PointSplatter;
    pageStatus.webgl = !this.splatter;
    pageStatus.renderer = this.splatter ? 'canvas' : 'webgl';
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(CLEAR_COLOUR);
    this.renderer.domElement.setAttribute('aria-label', '3D view of the map: drag to orbit, wheel to zoom, arrow keys to pan');
    this.renderer.domElement.tabIndex = 0;
    root.append(this.renderer.domElement);

    this.scene = new THREE.Scene();
    // Camera frame of the map: x right, y down, z forward (metres).
    this.camera = new THREE.PerspectiveCamera(55, 1, 0.01, 50);
    this.camera.up.set(0, -1, 0);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.listenToKeyEvents(this.renderer.domElement);
    this.controls.addEventListener('change', () => this.requestDraw());

    this.geometry = new THREE.BufferGeometry();
    this.material = new THREE.PointsMaterial({ size: POINT_SIZE, sizeAttenuation: false, vertexColors: true });
    this.points = new THREE.Points(this.geometry, this.material);
    this.points.frustumCulled = false;
    this.scene.add(this.points);

    this.targetMarker = ring(TARGET_RING);
    this.sampleMarker = ring(SAMPLE_RING);
    this.actionArrow = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), ARROW.length, ARROW.colour,
      ARROW.headLength, ARROW.headWidth);
    for (const m of [this.targetMarker, this.sampleMarker, this.actionArrow]) { m.visible = false; this.scene.add(m); }

    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(root);
    this.resize();
    this.loop = this.loop.bind(this);
    requestAnimationFrame(this.loop);
  }

  destroy() {
    this.disposed = true;
    this.resizeObserver.disconnect();
    this.controls.dispose();
    this.geometry.dispose();
    this.material.dispose();
    this.renderer.dispose();
  }

  resize() {
    const w = Math.max(1, this.root.clientWidth), hgt = Math.max(1, this.root.clientHeight);
    this.renderer.setSize(w, hgt);
    this.camera.aspect = w / hgt;
    this.camera.updateProjectionMatrix();
    this.requestDraw();
  }

  /** Takes a new map; it is drawn at the next animation frame unless a newer one comes first. */
  submit(frame) {
    if (this.pending && this.pending !== this.frame) pageStatus.framesSkipped += 1;
    this.pending = frame;
  }

  setLayer(layer) { this.layer = layer; this.recolour(); }
  setThreshold(t) { this.threshold = t; this.recolour(); }

  /** Marks a sample: its supervoxel (when the map is of its scene) and its target point. */
  setHighlight(segment, target) {
    this.highlight = segment;
    if (target) { this.sampleMarker.position.set(...target); this.sampleMarker.visible = true; }
    else this.sampleMarker.visible = false;
    this.recolour();
  }

  /** The last action: an arrow onto its target along −normal. */
  setLastAction(action) {
    if (!action || !action.target) { this.actionArrow.visible = false; this.arrow = null; this.requestDraw(); return; }
    const normal = new THREE.Vector3(...(action.normal || [0, 0, -1])).normalize();
    const target = new THREE.Vector3(...action.target);
    this.actionArrow.position.copy(target.clone().addScaledVector(normal, ARROW.length));
    this.actionArrow.setDirection(normal.clone().negate());
    this.actionArrow.visible = true;
    this.arrow = { from: this.actionArrow.position.clone(), to: target };
    this.requestDraw();
  }

  recolour() {
    if (this.frame && !this.pending) this.pending = this.frame;
    this.requestDraw();
  }

  requestDraw() { this.dirty = true; }

  /** Points the camera from the sensor at the middle of the map. */
  resetView() {
    const f = this.frame;
    const box = new THREE.Box3();
    if (f && f.n) {
      this.geometry.computeBoundingBox();
      box.copy(this.geometry.boundingBox);
    } else {
      box.set(new THREE.Vector3(-0.5, -0.3, 0.5), new THREE.Vector3(0.5, 0.3, 1.2));
    }
    const centre = box.getCenter(new THREE.Vector3());
    this.camera.position.set(0, 0, 0);
    this.controls.target.copy(centre);
    this.camera.lookAt(centre);
    this.controls.update();
    this.requestDraw();
  }

  /** Puts `frame` in the GPU buffers; true when its scene's positions went too. */
  upload(frame) {
    const n = frame.n;
    if (n > this.capacity) {
      this.capacity = Math.max(n, Math.ceil(this.capacity * 1.5));
      this.positions = new THREE.BufferAttribute(new Float32Array(3 * this.capacity), 3).setUsage(THREE.DynamicDrawUsage);
      this.colours = new THREE.BufferAttribute(new Uint8Array(3 * this.capacity), 3, true).setUsage(THREE.DynamicDrawUsage);
      this.geometry.setAttribute('position', this.positions);
      this.geometry.setAttribute('color', this.colours);
      this.uploadedPositions = null;
    }
    // Maps of the same scene share its positions: uploaded once per scene.
    const newScene = frame.positions !== this.uploadedPositions;
    if (newScene) {
      this.uploadedPositions = frame.positions;
      this.positions.array.set(frame.positions);
      this.positions.clearUpdateRanges();
      this.positions.addUpdateRange(0, 3 * n);
      this.positions.needsUpdate = true;
    }
    colourPoints(frame, this.layer, this.threshold, this.highlight, this.colours.array);
    this.colours.clearUpdateRanges();
    this.colours.addUpdateRange(0, 3 * n);
    this.colours.needsUpdate = true;
    this.geometry.setDrawRange(0, n);
    if (frame.target) { this.targetMarker.position.set(...frame.target); this.targetMarker.visible = true; }
    else this.targetMarker.visible = false;
    return newScene;
  }

  loop(now) {
    if (this.disposed) return;
    requestAnimationFrame(this.loop);
    const frame = this.pending;
    if (frame) {
      this.pending = null;
      const fresh = frame !== this.frame;
      const newScene = this.upload(frame);
      this.frame = frame;
      if (!this.viewSet && frame.n) { this.viewSet = true; this.resetView(); }
      this.dirty = true;
      if (fresh) this.drawnFresh = { frame, newScene };
    }
    if (!this.dirty) return;
    this.dirty = false;
    if (this.splatter) this.splat();
    else {
      this.targetMarker.quaternion.copy(this.camera.quaternion);
      this.sampleMarker.quaternion.copy(this.camera.quaternion);
      this.renderer.render(this.scene, this.camera);
    }
    pageStatus.pointsDrawn = this.renderer.info.render.points;
    if (this.drawnFresh) {
      const { frame: f, newScene } = this.drawnFresh;
      this.drawnFresh = null;
      pageStatus.framesDrawn += 1;
      pageStatus.lastFrame = { run: f.run, iteration: f.iteration, stream: f.stream, n: f.n,
        totalPoints: f.totalPoints, decimated: f.decimated };
      recordDrawLatency(performance.now() - f.receivedAt);
      if (!f.replay) recordCaptureToDraw(f.capturedMs, newScene);
      countMapDraw(now);
    }
  }

  /** Draws the view with PointSplatter: the same points, rings and arrow as the WebGL scene. */
  splat() {
    const n = this.frame && this.positions ? this.geometry.drawRange.count : 0;
    const rings = [];
    if (this.targetMarker.visible) rings.push({ ...TARGET_RING, position: this.targetMarker.position });
    if (this.sampleMarker.visible) rings.push({ ...SAMPLE_RING, position: this.sampleMarker.position });
    const arrows = this.arrow && this.actionArrow.visible ? [{ ...ARROW, ...this.arrow }] : [];
    this.renderer.render({ positions: this.positions?.array, colours: this.colours?.array, n: Number.isFinite(n) ? n : 0,
      size: POINT_SIZE }, this.camera, rings, arrows);
  }
}

const CLEAR_COLOUR = 0x111418;
const POINT_SIZE = 2;  // pixels (CSS), whatever the distance
const TARGET_RING = { colour: 0x39ff14, radius: 0.03 };
const SAMPLE_RING = { colour: 0xff00ff, radius: 0.035 };
const ARROW = { colour: 0xffaa00, length: 0.12, headLength: 0.03, headWidth: 0.02 };

/**
 * 'webgl' when the browser draws WebGL on a GPU, else 'canvas' (PointSplatter).
 * `renderer=webgl` or `renderer=canvas` in the page's query overrides the choice.
 */
export function chooseRenderer(search = window.location.search) {
  const asked = new URLSearchParams(search).get('renderer');
  if (asked === 'webgl' || asked === 'canvas') return asked;
  const probe = document.createElement('canvas');
  // A software WebGL is a "major performance caveat": the context is refused.
  const gl = probe.getContext('webgl2', { failIfMajorPerformanceCaveat: true })
    || probe.getContext('webgl', { failIfMajorPerformanceCaveat: true });
  if (!gl) return 'canvas';
  const debug = gl.getExtension('WEBGL_debug_renderer_info');
  const name = debug ? String(gl.getParameter(debug.UNMASKED_RENDERER_WEBGL)) : '';
  gl.getExtension('WEBGL_lose_context')?.loseContext();
  return /swiftshader|llvmpipe|softpipe|software/i.test(name) ? 'canvas' : 'webgl';
}

/** A flat ring facing the camera, marking a point. */
function ring({ colour, radius }) {
  const geometry = new THREE.RingGeometry(radius * 0.7, radius, 32);
  const material = new THREE.MeshBasicMaterial({ color: colour, side: THREE.DoubleSide, depthTest: false, transparent: true });
  const mesh = new THREE.Mesh(geometry, material);
  mesh.renderOrder = 10;
  return mesh;
}
