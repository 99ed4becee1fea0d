// The 3D view: cloud, boxes, leaves, edges, labels and the path, in world coordinates with z up.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { CSS2DObject, CSS2DRenderer } from 'three/examples/jsm/renderers/CSS2DRenderer.js';

const HIGHLIGHT = 0xffd54a;
const PATH = 0xff4fd8;
const EDGE = 0x4fc3f7;
const PATH_LIFT = 0.05;
// Corner i of a box has x from bit 0, y from bit 1, z from bit 2; the 12 edges as corner pairs.
const BOX_EDGES = [0, 1, 1, 3, 3, 2, 2, 0, 4, 5, 5, 7, 7, 6, 6, 4, 0, 4, 1, 5, 2, 6, 3, 7];

/** Line-segment vertices of the 12 edges of each box in BOXES (flat min xyz, max xyz, ...). */
function boxLines(boxes) {
  const count = Math.floor(boxes.length / 6);
  const out = new Float32Array(count * 24 * 3);
  let o = 0;
  for (let b = 0; b < count; b++) {
    const m = b * 6;
    for (const c of BOX_EDGES) {
      out[o++] = boxes[m + (c & 1 ? 3 : 0)];
      out[o++] = boxes[m + 1 + (c & 2 ? 3 : 0)];
      out[o++] = boxes[m + 2 + (c & 4 ? 3 : 0)];
    }
  }
  return out;
}

function lineObject(vertices, colour, opacity, options = {}) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(vertices, 3));
  const material = new THREE.LineBasicMaterial({
    color: colour,
    transparent: true,
    opacity,
    depthTest: options.depthTest ?? true,
    depthWrite: false,
  });
  const lines = new THREE.LineSegments(geometry, material);
  if (options.renderOrder) lines.renderOrder = options.renderOrder;
  return lines;
}

function dispose(object) {
  object.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    if (o.material) o.material.dispose();
    if (o.isCSS2DObject) o.element.remove();
  });
  if (object.parent) object.parent.remove(object);
}

/** A white disc on transparent, so points are drawn round. */
function discTexture() {
  const n = 32;
  const data = new Uint8Array(n * n * 4);
  for (let y = 0; y < n; y++) {
    for (let x = 0; x < n; x++) {
      const d = Math.hypot(x + 0.5 - n / 2, y + 0.5 - n / 2) / (n / 2);
      const i = (y * n + x) * 4;
      data[i] = data[i + 1] = data[i + 2] = 255;
      data[i + 3] = d <= 1 ? 255 : 0;
    }
  }
  const texture = new THREE.DataTexture(data, n, n);
  texture.needsUpdate = true;
  texture.magFilter = THREE.LinearFilter;
  texture.minFilter = THREE.LinearFilter;
  return texture;
}

function bboxArray(b) {
  return [b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]];
}

export class View {
  constructor(container, labelLayer) {
    this.container = container;
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(50, 1, 0.02, 1000);
    this.camera.up.set(0, 0, 1);
    this.webgl = false;
    this.error = null;
    try {
      this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
      this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
      this.renderer.setClearColor(0x101318);
      container.prepend(this.renderer.domElement);
      this.webgl = true;
    } catch (e) {
      this.renderer = null;
      this.error = `WebGL is not available (${e.message}); the 3D view is off`;
    }
    this.labels = new CSS2DRenderer();
    labelLayer.appendChild(this.labels.domElement);
    const eventTarget = this.renderer ? this.renderer.domElement : container;
    this.controls = new OrbitControls(this.camera, eventTarget);
    this.controls.enableDamping = true;
    this.controls.dampingFactor = 0.12;
    this.controls.screenSpacePanning = true;
    this.controls.addEventListener('change', () => this.requestRender());

    this.groups = {};
    for (const name of ['cloud', 'leaves', 'boxes', 'edges', 'labels', 'edgeLabels', 'grid', 'path', 'highlight']) {
      this.groups[name] = new THREE.Group();
      this.scene.add(this.groups[name]);
    }
    this.nodes = new Map();
    this.highlightedId = null;
    this.edgesOn = false;
    this.frames = 0;
    this.dirty = true;
    this.tween = null;
    this.onLabelClick = () => {};

    new ResizeObserver(() => this.resize()).observe(container);
    this.resize();
    const tick = (time) => {
      requestAnimationFrame(tick);
      this.step(time);
    };
    requestAnimationFrame(tick);
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
    if (this.renderer) this.renderer.setSize(w, h);
    this.labels.setSize(w, h);
    this.requestRender();
  }

  requestRender() {
    this.dirty = true;
  }

  step(time) {
    if (this.tween) {
      const t = Math.min(1, (time - (this.tween.start ??= time)) / this.tween.duration);
      const e = t * t * (3 - 2 * t);
      this.controls.target.lerpVectors(this.tween.fromTarget, this.tween.toTarget, e);
      this.camera.position.lerpVectors(this.tween.fromPos, this.tween.toPos, e);
      if (t >= 1) this.tween = null;
      this.dirty = true;
    }
    if (this.controls.update()) this.dirty = true;
    if (!this.dirty) return;
    this.dirty = false;
    if (this.renderer) this.renderer.render(this.scene, this.camera);
    this.labels.render(this.scene, this.camera);
    this.frames++;
  }

  /** Builds every layer from the graph (nodes, edges), the cloud and the node colours. */
  setScene(graph, cloud, colours, floorZ) {
    this.graph = graph;
    this.floorZ = floorZ;
    const b = graph.bounds;
    this.bounds = new THREE.Box3(new THREE.Vector3(...b.min), new THREE.Vector3(...b.max));

    if (cloud && cloud.count > 0) {
      const geometry = new THREE.BufferGeometry();
      geometry.setAttribute('position', new THREE.BufferAttribute(cloud.positions, 3));
      this.baseColours = cloud.colours;
      this.cloudColours = new THREE.BufferAttribute(Uint8Array.from(cloud.colours), 3, true);
      geometry.setAttribute('color', this.cloudColours);
      this.cloudIds = cloud.ids;
      this.pointMaterial = new THREE.PointsMaterial({
        size: 0.025,
        vertexColors: true,
        sizeAttenuation: true,
        map: discTexture(),
        alphaTest: 0.5,
        transparent: false,
      });
      this.points = new THREE.Points(geometry, this.pointMaterial);
      this.groups.cloud.add(this.points);
    }

    for (const node of graph.nodes) {
      const colour = colours.get(node.id);
      const box = lineObject(boxLines(bboxArray(node.bbox)), colour, 0.75);
      box.userData.id = node.id;
      this.groups.boxes.add(box);
      const element = document.createElement('div');
      element.className = 'nlabel';
      element.textContent = node.label;
      element.title = `#${node.id} ${node.caption || node.label}`;
      element.dataset.testid = 'node-label';
      element.dataset.id = String(node.id);
      element.addEventListener('pointerdown', (e) => e.stopPropagation());
      element.addEventListener('click', (e) => {
        e.stopPropagation();
        this.onLabelClick(node.id);
      });
      const label = new CSS2DObject(element);
      label.position.set(node.centre[0], node.centre[1], node.bbox.max[2] + 0.06);
      label.center.set(0.5, 1);
      this.groups.labels.add(label);
      this.nodes.set(node.id, { node, colour, box, label, leaves: null });
    }

    this.buildEdges();
    this.buildGrid();
    this.resetView(false);
  }

  buildEdges() {
    const edges = (this.graph.edges || []).filter((e) => this.nodes.has(e.a) && this.nodes.has(e.b));
    const vertices = new Float32Array(edges.length * 6);
    edges.forEach((e, i) => {
      const a = this.nodes.get(e.a);
      const b = this.nodes.get(e.b);
      vertices.set(a.node.centre, i * 6);
      vertices.set(b.node.centre, i * 6 + 3);
      const element = document.createElement('div');
      element.className = 'elabel';
      element.textContent = e.relations && e.relations.length ? e.relations.join(', ') : `${e.distance.toFixed(2)} m`;
      element.dataset.testid = 'edge-label';
      const label = new CSS2DObject(element);
      label.position.set(
        (a.node.centre[0] + b.node.centre[0]) / 2,
        (a.node.centre[1] + b.node.centre[1]) / 2,
        (a.node.centre[2] + b.node.centre[2]) / 2,
      );
      label.userData = { a: e.a, b: e.b };
      this.groups.edgeLabels.add(label);
    });
    this.groups.edges.add(lineObject(vertices, EDGE, 0.3));
    this.incidentEdges = null;
    this.updateEdgeLabels();
  }

  buildGrid() {
    const size = this.bounds.getSize(new THREE.Vector3());
    const extent = Math.ceil(Math.max(size.x, size.y)) + 2;
    const grid = new THREE.GridHelper(extent, extent, 0x2a3140, 0x1d222c);
    grid.rotation.x = Math.PI / 2;
    const c = this.bounds.getCenter(new THREE.Vector3());
    grid.position.set(Math.round(c.x), Math.round(c.y), this.floorZ - 0.01);
    this.groups.grid.add(grid);
  }

  /** Shows or hides a layer: cloud, leaves, boxes, edges, labels. */
  setLayer(name, on) {
    if (name === 'edges') {
      this.edgesOn = on;
      this.groups.edges.visible = on;
      this.updateEdgeLabels();
    } else {
      this.groups[name].visible = on;
    }
    this.requestRender();
  }

  layerVisible(name) {
    return this.groups[name].visible;
  }

  /** Relation labels: of the edges at the highlighted node, or of all edges when few and none is. */
  updateEdgeLabels() {
    const id = this.highlightedId;
    const all = id === null && this.groups.edgeLabels.children.length <= 40;
    let shown = 0;
    for (const label of this.groups.edgeLabels.children) {
      const { a, b } = label.userData;
      label.visible = this.edgesOn && (all || a === id || b === id);
      if (label.visible) shown++;
    }
    this.edgeLabelsShown = shown;
    this.requestRender();
  }

  setPointSize(size) {
    if (this.pointMaterial) this.pointMaterial.size = size;
    this.requestRender();
  }

  /** Adds the occupied octree leaves of node ID (flat boxes) to the leaves layer. */
  setLeaves(id, boxes) {
    const entry = this.nodes.get(id);
    if (!entry || entry.leaves) return;
    entry.leaves = lineObject(boxLines(boxes), entry.colour, 0.55);
    entry.leafCount = boxes.length / 6;
    this.groups.leaves.add(entry.leaves);
    this.applyHighlightStyle();
  }

  leafBoxes() {
    let n = 0;
    for (const e of this.nodes.values()) if (e.leaves) n += e.leafCount;
    return n;
  }

  /** Highlights node ID (or none with null): its box, label and points stand out, the rest dims. */
  highlight(id) {
    this.highlightedId = id !== null && this.nodes.has(id) ? id : null;
    dispose(this.groups.highlight);
    this.groups.highlight = new THREE.Group();
    this.scene.add(this.groups.highlight);
    const entry = this.highlightedId === null ? null : this.nodes.get(this.highlightedId);
    if (entry) {
      const bb = entry.node.bbox;
      this.groups.highlight.add(lineObject(boxLines(bboxArray(bb)), HIGHLIGHT, 1, { depthTest: false, renderOrder: 10 }));
      const size = new THREE.Vector3(...bb.max).sub(new THREE.Vector3(...bb.min));
      const fill = new THREE.Mesh(
        new THREE.BoxGeometry(Math.max(size.x, 0.01), Math.max(size.y, 0.01), Math.max(size.z, 0.01)),
        new THREE.MeshBasicMaterial({ color: HIGHLIGHT, transparent: true, opacity: 0.1, depthWrite: false }),
      );
      fill.position.set((bb.min[0] + bb.max[0]) / 2, (bb.min[1] + bb.max[1]) / 2, (bb.min[2] + bb.max[2]) / 2);
      this.groups.highlight.add(fill);
      // Edges at the node, drawn brighter.
      const incident = (this.graph.edges || []).filter((e) => e.a === entry.node.id || e.b === entry.node.id);
      const v = new Float32Array(incident.length * 6);
      incident.forEach((e, i) => {
        const a = this.nodes.get(e.a);
        const b = this.nodes.get(e.b);
        if (a && b) {
          v.set(a.node.centre, i * 6);
          v.set(b.node.centre, i * 6 + 3);
        }
      });
      const lines = lineObject(v, EDGE, 0.95);
      this.groups.edges.add(lines);
      if (this.incidentEdges) dispose(this.incidentEdges);
      this.incidentEdges = lines;
    } else if (this.incidentEdges) {
      dispose(this.incidentEdges);
      this.incidentEdges = null;
    }
    this.applyHighlightStyle();
    this.dimCloud();
    this.updateEdgeLabels();
  }

  applyHighlightStyle() {
    const id = this.highlightedId;
    for (const e of this.nodes.values()) {
      const on = id === null || e.node.id === id;
      e.box.material.opacity = on ? 0.75 : 0.22;
      if (e.leaves) e.leaves.material.opacity = on ? 0.6 : 0.1;
      e.label.element.classList.toggle('hl', e.node.id === id);
      e.label.element.classList.toggle('dim', !on);
    }
    this.requestRender();
  }

  dimCloud() {
    if (!this.points) return;
    const out = this.cloudColours.array;
    const base = this.baseColours;
    const id = this.highlightedId;
    if (id === null) {
      out.set(base);
    } else {
      const ids = this.cloudIds;
      for (let i = 0; i < ids.length; i++) {
        const k = i * 3;
        if (ids[i] === id) {
          out[k] = base[k];
          out[k + 1] = base[k + 1];
          out[k + 2] = base[k + 2];
        } else {
          const grey = (base[k] * 0.3 + base[k + 1] * 0.59 + base[k + 2] * 0.11) * 0.35 + 18;
          out[k] = grey;
          out[k + 1] = grey;
          out[k + 2] = grey + 4;
        }
      }
    }
    this.cloudColours.needsUpdate = true;
    this.requestRender();
  }

  /** Moves the camera smoothly to look at node ID from the current direction. */
  focus(id) {
    const entry = this.nodes.get(id);
    if (!entry) return;
    const bb = entry.node.bbox;
    const centre = new THREE.Vector3((bb.min[0] + bb.max[0]) / 2, (bb.min[1] + bb.max[1]) / 2, (bb.min[2] + bb.max[2]) / 2);
    const diag = new THREE.Vector3(...bb.max).distanceTo(new THREE.Vector3(...bb.min));
    const distance = Math.max(3.5, diag * 2.5);
    const dir = this.camera.position.clone().sub(this.controls.target).normalize();
    if (dir.z < 0.35) dir.z = 0.35;
    dir.normalize();
    this.moveTo(centre, centre.clone().addScaledVector(dir, distance));
  }

  moveTo(target, position, duration = 450) {
    this.tween = {
      fromTarget: this.controls.target.clone(),
      toTarget: target.clone(),
      fromPos: this.camera.position.clone(),
      toPos: position.clone(),
      duration,
    };
    this.requestRender();
  }

  /** The whole scene seen from above at an angle. */
  resetView(animate = true) {
    const centre = this.bounds.getCenter(new THREE.Vector3());
    const radius = Math.max(0.5, this.bounds.getSize(new THREE.Vector3()).length() / 2);
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    const distance = (radius / Math.sin(fov / 2)) * (this.camera.aspect < 1 ? 1.1 / this.camera.aspect : 0.8);
    const dir = new THREE.Vector3(-0.45, -0.95, 1.05).normalize();
    const position = centre.clone().addScaledVector(dir, distance);
    if (animate) {
      this.moveTo(centre, position);
    } else {
      this.controls.target.copy(centre);
      this.camera.position.copy(position);
      this.controls.update();
      this.requestRender();
    }
  }

  setCamera(position, target) {
    this.tween = null;
    this.controls.target.set(...target);
    this.camera.position.set(...position);
    this.controls.update();
    this.requestRender();
  }

  /** Draws the path (array of [x,y,z]) as a tube; null clears it. */
  setPath(points) {
    for (const o of [...this.groups.path.children]) if (o.userData.kind === 'path') dispose(o);
    this.pathLength = 0;
    if (!points || points.length < 2) {
      this.requestRender();
      return;
    }
    // Drawn a little above the returned points, which lie on the floor, so the floor cloud does not hide it.
    const v = points.map((p) => new THREE.Vector3(p[0], p[1], p[2] + PATH_LIFT));
    const curve = new THREE.CurvePath();
    for (let i = 1; i < v.length; i++) if (!v[i].equals(v[i - 1])) curve.add(new THREE.LineCurve3(v[i - 1], v[i]));
    if (curve.curves.length > 0) {
      const segments = Math.min(4000, Math.max(16, curve.curves.length * 8));
      const tube = new THREE.Mesh(
        new THREE.TubeGeometry(curve, segments, 0.04, 8, false),
        new THREE.MeshBasicMaterial({ color: PATH }),
      );
      tube.userData.kind = 'path';
      this.groups.path.add(tube);
    }
    // The same polyline through walls, faint, so the path is never fully hidden.
    const line = new THREE.Line(
      new THREE.BufferGeometry().setFromPoints(v),
      new THREE.LineBasicMaterial({ color: PATH, transparent: true, opacity: 0.35, depthTest: false }),
    );
    line.renderOrder = 5;
    line.userData.kind = 'path';
    this.groups.path.add(line);
    this.requestRender();
  }

  /** Start / goal markers (each [x,y,z] or null). */
  setMarkers(start, goal) {
    for (const o of [...this.groups.path.children]) if (o.userData.kind === 'marker') dispose(o);
    const add = (p, colour) => {
      if (!p) return;
      const m = new THREE.Mesh(new THREE.SphereGeometry(0.08, 20, 12), new THREE.MeshBasicMaterial({ color: colour }));
      m.position.set(p[0], p[1], p[2] + PATH_LIFT);
      m.userData.kind = 'marker';
      this.groups.path.add(m);
    };
    add(start, 0x7bd88f);
    add(goal, 0xff7a7a);
    this.requestRender();
  }

  /** Client (page) coordinates of world point P, and whether it is in front of the camera. */
  project(p) {
    const v = new THREE.Vector3(p[0], p[1], p[2]).project(this.camera);
    const rect = this.container.getBoundingClientRect();
    return {
      x: rect.left + ((v.x + 1) / 2) * rect.width,
      y: rect.top + ((1 - v.y) / 2) * rect.height,
      visible: v.z >= -1 && v.z <= 1 && Math.abs(v.x) <= 1 && Math.abs(v.y) <= 1,
    };
  }

  ray(clientX, clientY) {
    const rect = this.container.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - rect.left) / rect.width) * 2 - 1, -((clientY - rect.top) / rect.height) * 2 + 1);
    const raycaster = new THREE.Raycaster();
    raycaster.setFromCamera(ndc, this.camera);
    return raycaster;
  }

  /** The point of the floor plane under the client point, or null. */
  floorPoint(clientX, clientY) {
    const plane = new THREE.Plane(new THREE.Vector3(0, 0, 1), -this.floorZ);
    const hit = this.ray(clientX, clientY).ray.intersectPlane(plane, new THREE.Vector3());
    return hit ? [hit.x, hit.y, hit.z] : null;
  }

  /** The node whose cloud point is nearest along the ray under the client point, or null. */
  pickNode(clientX, clientY) {
    if (!this.points || !this.groups.cloud.visible) return null;
    const raycaster = this.ray(clientX, clientY);
    raycaster.params.Points.threshold = Math.max(0.02, this.pointMaterial.size * 0.7);
    for (const hit of raycaster.intersectObject(this.points)) {
      const id = this.cloudIds[hit.index];
      if (id >= 0 && this.nodes.has(id)) return id;
    }
    return null;
  }
}
