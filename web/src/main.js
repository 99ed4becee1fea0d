// Octree-Graph viewer: wires the data source, the 3D view and the side panels; exposes window.ogViewer.
import { loadSource } from './data.js';
import { planSteps } from './plan_steps.js';
import { View } from './view.js';

const $ = (id) => document.getElementById(id);

function el(tag, props = {}, children = []) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === 'class') e.className = v;
    else if (k === 'testid') e.dataset.testid = v;
    else if (k === 'text') e.textContent = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of [].concat(children)) e.append(c);
  return e;
}

function fallbackColour(id) {
  const h = (id * 0.618033988749895) % 1;
  const s = 0.6;
  const l = 0.6;
  const f = (n) => {
    const k = (n + h * 12) % 12;
    return l - s * Math.min(l, 1 - l) * Math.max(-1, Math.min(k - 3, 9 - k, 1));
  };
  return (Math.round(f(0) * 255) << 16) | (Math.round(f(8) * 255) << 8) | Math.round(f(4) * 255);
}

/** Node colour = the mean colour of its cloud points (the cloud is coloured by instance). */
function nodeColours(graph, cloud) {
  const sums = new Map();
  if (cloud) {
    for (let i = 0; i < cloud.count; i++) {
      const id = cloud.ids[i];
      if (id < 0) continue;
      let s = sums.get(id);
      if (!s) sums.set(id, (s = [0, 0, 0, 0]));
      s[0] += cloud.colours[i * 3];
      s[1] += cloud.colours[i * 3 + 1];
      s[2] += cloud.colours[i * 3 + 2];
      s[3]++;
    }
  }
  const colours = new Map();
  for (const node of graph.nodes) {
    const s = sums.get(node.id);
    if (!s) {
      colours.set(node.id, fallbackColour(node.id));
      continue;
    }
    let [r, g, b] = [s[0] / s[3], s[1] / s[3], s[2] / s[3]];
    const max = Math.max(r, g, b, 1);
    const boost = max < 150 ? 150 / max : 1; // lines on a dark background need some brightness
    [r, g, b] = [r, g, b].map((c) => Math.min(255, Math.round(c * boost)));
    colours.set(node.id, (r << 16) | (g << 8) | b);
  }
  return colours;
}

function floorHeight(graph) {
  const floors = graph.nodes.filter((n) => /\bfloor\b/i.test(n.label)).map((n) => n.centre[2]);
  if (floors.length === 0) return graph.bounds.min[2];
  floors.sort((a, b) => a - b);
  return floors[Math.floor(floors.length / 2)];
}

const hex = (c) => `#${c.toString(16).padStart(6, '0')}`;
const fmt = (v, d = 2) => (typeof v === 'number' && Number.isFinite(v) ? v.toFixed(d) : '–');
const compact = (n) => (typeof n !== 'number' ? '' : n >= 1e6 ? `${(n / 1e6).toFixed(1)}M` : n >= 1e4 ? `${Math.round(n / 1e3)}k` : n >= 1e3 ? `${(n / 1e3).toFixed(1)}k` : String(n));
const xyz = (p) => `(${p.map((c) => c.toFixed(2)).join(', ')})`;

class App {
  constructor() {
    this.state = {
      highlighted: null,
      answers: [],
      best: undefined,
      path: null,
      plan: null,
      picking: false,
      start: null,
      goal: null,
      busy: 0,
      error: null,
    };
    this.view = new View($('view'), $('labels'));
    this.view.onLabelClick = (id) => this.select(id, { focus: true });
  }

  async start() {
    let source;
    try {
      source = await loadSource();
    } catch (e) {
      this.fail(`Could not load the scene: ${e.message}`);
      throw e;
    }
    this.source = source;
    const { graph, cloud } = source;
    this.graph = graph;
    this.byId = new Map(graph.nodes.map((n) => [n.id, n]));
    this.colours = nodeColours(graph, cloud);
    this.cloud = cloud;
    this.view.setScene(graph, cloud, this.colours, floorHeight(graph));
    for (const [name, box] of Object.entries(this.layerBoxes())) this.view.setLayer(name, box.checked);
    this.fillHeader();
    this.fillList();
    this.bindControls();
    this.applyCapabilities();
    $('loading').classList.add('done');
    if (this.view.error) this.banner(this.view.error);
    if ($('layerLeaves').checked) await this.loadLeaves();
    await new Promise((resolve) => {
      const wait = () => (this.view.frames > 0 ? resolve() : requestAnimationFrame(wait));
      wait();
    });
  }

  fail(message) {
    this.state.error = message;
    const box = $('loading');
    box.textContent = message;
    box.classList.add('error');
    box.classList.remove('done');
  }

  layerBoxes() {
    return {
      cloud: $('layerCloud'),
      leaves: $('layerLeaves'),
      boxes: $('layerBoxes'),
      edges: $('layerEdges'),
      labels: $('layerLabels'),
    };
  }

  fillHeader() {
    const g = this.graph;
    const parts = [g.scene || 'scene', `${g.nodes.length} nodes`, `${(g.edges || []).length} edges`];
    if (this.cloud) parts.push(`${this.cloud.count.toLocaleString('en-US')} points`);
    $('sceneName').textContent = parts.join(' · ');
    $('sceneName').title = g.encoder ? `encoder: ${g.encoder}` : '';
    document.title = `${g.scene || 'scene'} – Octree-Graph viewer`;
  }

  fillList() {
    const list = $('nodeList');
    list.replaceChildren();
    this.items = new Map();
    for (const node of [...this.graph.nodes].sort((a, b) => a.id - b.id)) {
      const li = el('li', { testid: 'node-item', 'data-id': String(node.id), title: node.caption || node.label }, [
        el('span', { class: 'swatch', style: `background:${hex(this.colours.get(node.id))}` }),
        el('span', { class: 'id', text: String(node.id) }),
        el('span', { class: 'name', text: node.label }),
        el('span', { class: 'score', title: 'points', text: compact(node.points) }),
      ]);
      li.addEventListener('click', () => this.select(node.id, { focus: true }));
      list.append(li);
      this.items.set(node.id, li);
    }
    this.filterList();
  }

  filterList() {
    const q = $('nodeSearch').value.trim().toLowerCase();
    let shown = 0;
    for (const node of this.graph.nodes) {
      const hay = `${node.label} ${node.caption || ''} #${node.id}`.toLowerCase();
      const match = q === '' || hay.includes(q) || String(node.id) === q.replace(/^#/, '');
      this.items.get(node.id).hidden = !match;
      if (match) shown++;
    }
    const total = this.graph.nodes.length;
    $('nodeCount').textContent = q === '' ? `${total} nodes` : `${shown} of ${total} nodes`;
  }

  bindControls() {
    $('nodeSearch').addEventListener('input', () => this.filterList());
    $('nodeSearch').addEventListener('keydown', (e) => {
      if (e.key !== 'Enter') return;
      const first = [...this.items.entries()].find(([, li]) => !li.hidden);
      if (first) this.select(first[0], { focus: true });
    });
    for (const [name, box] of Object.entries(this.layerBoxes())) {
      box.addEventListener('change', async () => {
        this.view.setLayer(name, box.checked);
        if (name === 'leaves' && box.checked) await this.loadLeaves();
      });
    }
    $('pointSize').addEventListener('input', (e) => this.view.setPointSize(Number(e.target.value)));
    $('resetView').addEventListener('click', () => this.view.resetView());
    $('queryForm').addEventListener('submit', (e) => {
      e.preventDefault();
      this.runQuery($('queryInput').value);
    });
    $('pickButton').addEventListener('click', () => this.setPicking(!this.state.picking));
    $('clearPath').addEventListener('click', () => this.clearPath());
    $('goalForm').addEventListener('submit', (e) => {
      e.preventDefault();
      this.planToQuery($('goalInput').value);
    });
    document.addEventListener('keydown', (e) => {
      if (e.key !== 'Escape') return;
      if (this.state.picking) this.setPicking(false);
      else this.select(null);
    });
    // A click (not a drag) in the view: pick a floor point or select a node.
    const target = this.view.renderer ? this.view.renderer.domElement : $('view');
    let down = null;
    target.addEventListener('pointerdown', (e) => {
      down = { x: e.clientX, y: e.clientY, button: e.button };
    });
    target.addEventListener('pointerup', (e) => {
      if (!down || down.button !== 0) return;
      const moved = Math.hypot(e.clientX - down.x, e.clientY - down.y);
      down = null;
      if (moved > 5) return;
      if (this.state.picking) this.pickFloor(e.clientX, e.clientY);
      else this.select(this.view.pickNode(e.clientX, e.clientY));
    });
  }

  applyCapabilities() {
    const caps = this.graph.capabilities || {};
    const query = caps.query !== false && !this.source.embedded;
    const plan = caps.plan !== false && !this.source.embedded;
    for (const id of ['queryInput', 'querySubmit']) $(id).disabled = !query;
    for (const id of ['pickButton', 'algorithm', 'clearPath', 'goalInput', 'goalSubmit']) $(id).disabled = !plan;
    $('goalInput').disabled = $('goalSubmit').disabled = !plan || !query;
    if (this.source.embedded) {
      $('embeddedHint').hidden = false;
    } else {
      if (!query) this.status('queryStatus', 'this server does not answer queries');
      if (!plan) this.status('pathStatus', 'this server does not plan paths');
      if (plan) this.status('pathStatus', 'Pick on floor: click a start, then a goal (or type a goal and press Go).');
    }
  }

  status(id, text, kind = '') {
    const box = $(id);
    box.textContent = text;
    box.className = `status${kind ? ` ${kind}` : ''}`;
  }

  banner(text) {
    const b = $('banner');
    b.textContent = text || '';
    b.classList.toggle('show', Boolean(text));
  }

  async loadLeaves() {
    const pending = this.graph.nodes.filter((n) => !this.view.nodes.get(n.id).leaves).map((n) => n.id);
    if (pending.length === 0) return;
    if (this.leavesLoading) return this.leavesLoading;
    let done = 0;
    const worker = async () => {
      while (pending.length) {
        const id = pending.shift();
        try {
          this.view.setLeaves(id, await this.source.leaves(id));
        } catch (e) {
          this.banner(`leaves of node ${id}: ${e.message}`);
        }
        done++;
        if (pending.length) this.banner(`loading octree leaves… ${done}/${this.graph.nodes.length}`);
      }
    };
    this.state.busy++;
    this.leavesLoading = Promise.all(Array.from({ length: 6 }, worker)).then(() => {
      this.state.busy--;
      this.leavesLoading = null;
      if ($('banner').textContent.startsWith('loading octree leaves')) this.banner('');
    });
    return this.leavesLoading;
  }

  /** Highlights node ID (null clears), in the view, the list and the details panel. */
  select(id, { focus = false } = {}) {
    if (id !== null && !this.byId.has(id)) id = null;
    this.state.highlighted = id;
    this.view.highlight(id);
    for (const [nid, li] of this.items) li.classList.toggle('sel', nid === id);
    for (const li of $('answers').children) li.classList.toggle('best', Number(li.dataset.id) === id);
    $('app').dataset.highlighted = id === null ? '' : String(id);
    this.showDetails(id);
    if (id !== null) {
      const li = this.items.get(id);
      if (li && !li.hidden) li.scrollIntoView({ block: 'nearest' });
      if (focus) this.view.focus(id);
    }
  }

  showDetails(id) {
    const box = $('details');
    if (id === null) {
      box.replaceChildren(el('div', { class: 'empty', text: 'Click a node in the list or the view.' }));
      return;
    }
    const n = this.byId.get(id);
    const size = n.bbox.max.map((v, i) => v - n.bbox.min[i]);
    const rows = [
      ['id', `#${n.id}`],
      ['score', fmt(n.score, 3)],
      ['centre', xyz(n.centre)],
      ['size', `${size.map((v) => v.toFixed(2)).join(' × ')} m`],
      ['points', String(n.points ?? '–')],
      ['leaves', String(n.leaves ?? '–')],
    ];
    const edges = (this.graph.edges || []).filter((e) => e.a === id || e.b === id);
    edges.sort((a, b) => a.distance - b.distance);
    const rels = edges.slice(0, 12).map((e) => {
      const other = this.byId.get(e.a === id ? e.b : e.a);
      const link = el('a', { text: `${other.label} #${other.id}`, onclick: () => this.select(other.id, { focus: true }) });
      const text = e.relations && e.relations.length ? e.relations.join(', ') : 'related';
      return el('div', {}, [el('span', { class: 'rel', text }), ' ', link, ` · ${e.distance.toFixed(2)} m`]);
    });
    box.replaceChildren(
      el('h3', { text: n.label }),
      el('div', { class: 'cap', text: n.caption || '' }),
      el('table', {}, rows.map(([k, v]) => el('tr', {}, [el('td', { text: k }), el('td', { text: v })]))),
      ...(rels.length ? [el('div', { class: 'empty', style: 'margin-top:6px', text: `${edges.length} edges` }), ...rels] : []),
    );
  }

  async runQuery(text) {
    text = text.trim();
    if (!text) {
      this.status('queryStatus', 'type what to look for, e.g. “the chair near the table”', 'error');
      return;
    }
    this.status('queryStatus', 'searching…');
    this.state.busy++;
    try {
      const r = await this.source.query(text, 5);
      this.state.answers = r.answers || [];
      this.state.best = r.best ?? null;
      this.state.plan = r.plan ?? null;
      this.showAnswers(r);
      if (this.state.best === null) {
        this.status('queryStatus', `nothing in the scene matches “${text}”`, 'error');
        this.select(null);
      } else {
        const best = this.byId.get(this.state.best);
        this.status('queryStatus', `best: ${best ? best.label : '?'} #${this.state.best}`, 'ok');
        this.select(this.state.best, { focus: true });
      }
    } catch (e) {
      this.state.answers = [];
      this.state.best = undefined;
      this.showAnswers({ answers: [] });
      this.status('queryStatus', e.message, 'error');
    } finally {
      this.state.busy--;
    }
  }

  showAnswers(r) {
    const list = $('answers');
    list.replaceChildren();
    (r.answers || []).forEach((a, i) => {
      const li = el('li', { testid: 'answer', 'data-id': String(a.id) }, [
        el('span', { class: 'rank', text: String(i + 1) }),
        el('span', { class: 'swatch', style: `background:${hex(this.colours.get(a.id) ?? 0x888888)}` }),
        el('span', { class: 'name', text: `${a.label} #${a.id}` }),
        el('span', { class: 'score', text: fmt(a.score, 3) }),
      ]);
      if (a.id === r.best) li.classList.add('best');
      li.addEventListener('click', () => this.select(a.id, { focus: true }));
      list.append(li);
    });
    const steps = $('planSteps');
    steps.replaceChildren();
    for (const s of planSteps(r.plan)) {
      const li = el('li', { testid: 'plan-step' });
      if (s.text) li.textContent = s.text;
      else if (s.relation) li.append('keep ', el('b', { text: s.find }), ` ${s.relation} `, s.anchors.join(' and '));
      else li.append('find ', el('b', { text: s.find }));
      steps.append(li);
    }
    const notes = r.plan && Array.isArray(r.plan.notes) ? r.plan.notes : [];
    for (const note of notes) steps.append(el('li', { testid: 'plan-note', text: note }));
  }

  setPicking(on) {
    this.state.picking = on;
    $('pickButton').classList.toggle('active', on);
    $('view').classList.toggle('picking', on);
    if (on) {
      this.state.start = null;
      this.state.goal = null;
      this.view.setMarkers(null, null);
      this.banner('click the START point on the floor (Esc cancels)');
    } else {
      this.banner('');
    }
  }

  pickFloor(x, y) {
    const p = this.view.floorPoint(x, y);
    if (!p) {
      this.banner('that is not on the floor: click lower in the view');
      return;
    }
    if (!this.state.start) {
      this.state.start = p;
      this.view.setMarkers(p, null);
      this.banner('now click the GOAL point, or type a goal and press Go');
      this.status('pathStatus', `start ${xyz(p)}`);
      return;
    }
    this.state.goal = p;
    this.view.setMarkers(this.state.start, p);
    this.setPicking(false);
    this.plan({ from: this.state.start, to: p });
  }

  planToQuery(text) {
    text = text.trim();
    if (!text) {
      this.status('pathStatus', 'type a goal, e.g. “the sofa”', 'error');
      return;
    }
    if (!this.state.start) {
      this.status('pathStatus', 'pick a start point first (Pick on floor, then click the floor)', 'error');
      if (!this.state.picking) this.setPicking(true);
      return;
    }
    this.setPicking(false);
    this.view.setMarkers(this.state.start, null);
    this.plan({ from: this.state.start, to_query: text });
  }

  async plan(request) {
    request.algorithm = $('algorithm').value;
    this.status('pathStatus', 'planning…');
    $('pathInfo').textContent = '';
    this.state.busy++;
    try {
      const r = await this.source.plan(request);
      if (!r.found) {
        this.state.path = { ...r, path: [] };
        this.view.setPath(null);
        this.status('pathStatus', r.message || 'no path', 'error');
        return;
      }
      this.state.path = r;
      this.view.setPath(r.path);
      const last = r.path[r.path.length - 1];
      this.view.setMarkers(request.from, last);
      const algo = r.algorithm === 'jps' ? 'JPS' : r.algorithm === 'astar' ? 'A*'
        : r.algorithm === 'multires' ? 'multi-resolution A*' : r.algorithm;
      const info = $('pathInfo');
      info.replaceChildren(
        el('b', { testid: 'path-length-m', text: `${r.length_m.toFixed(2)} m` }),
        ` · ${fmt(r.time_ms, 1)} ms · ${algo} · ${r.path.length} waypoints`,
      );
      const goal = r.goal_node ?? null;
      const goalNode = goal === null ? null : this.byId.get(goal);
      this.status('pathStatus', goalNode ? `to ${goalNode.label} #${goal}` : r.message || 'path found', 'ok');
      if (goalNode) this.select(goal);
    } catch (e) {
      this.state.path = null;
      this.view.setPath(null);
      this.status('pathStatus', e.message, 'error');
    } finally {
      this.state.busy--;
      $('app').dataset.pathPoints = String(this.pathPoints());
    }
  }

  clearPath() {
    this.state.path = null;
    this.state.start = null;
    this.state.goal = null;
    this.setPicking(false);
    this.view.setPath(null);
    this.view.setMarkers(null, null);
    $('pathInfo').textContent = '';
    this.status('pathStatus', 'Pick on floor: click a start, then a goal (or type a goal and press Go).');
  }

  pathPoints() {
    return this.state.path && Array.isArray(this.state.path.path) ? this.state.path.path.length : 0;
  }
}

const app = new App();
const ready = app.start();
ready.catch((e) => console.error(e));

// Test hooks: state without pixel guessing.
window.ogViewer = {
  ready,
  app,
  mode: () => (app.source ? (app.source.embedded ? 'embedded' : 'serve') : null),
  error: () => app.state.error,
  webgl: () => app.view.webgl,
  frames: () => app.view.frames,
  busy: () => app.state.busy > 0,
  nodeCount: () => (app.graph ? app.graph.nodes.length : 0),
  listedNodes: () => [...(app.items || new Map()).entries()].filter(([, li]) => !li.hidden).map(([id]) => id),
  renderedNodes: () => app.view.nodes.size,
  nodeLabelsShown: () =>
    [...app.view.nodes.values()].filter((e) => e.label.visible && e.label.element.style.display !== 'none' && app.view.layerVisible('labels'))
      .length,
  edgeLabelsShown: () => app.view.edgeLabelsShown || 0,
  cloudPoints: () => (app.cloud ? app.cloud.count : 0),
  leafBoxes: () => app.view.leafBoxes(),
  highlighted: () => app.state.highlighted,
  answers: () => app.state.answers.map((a) => a.id),
  best: () => app.state.best,
  pathPoints: () => app.pathPoints(),
  pathEnds: () => ({ start: app.state.start, goal: app.state.goal }),
  picking: () => app.state.picking,
  pathInfo: () => (app.state.path ? { ...app.state.path, points: app.pathPoints() } : null),
  floorZ: () => app.view.floorZ,
  project: (p) => app.view.project(p),
  floorPoint: (x, y) => app.view.floorPoint(x, y),
  select: (id, focus = true) => app.select(id, { focus }),
  setCamera: (position, target) => app.view.setCamera(position, target),
  resetView: () => app.view.resetView(false),
};
