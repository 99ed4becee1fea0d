// Development stand-in for `octree-graph serve` (viewer work without the C++ server).
// Serves web/dist and the docs/viewer-api JSON from `octree-graph export --json --leaves` output
// and an instances.ply; /api/query matches labels, /api/plan draws a straight two-leg path.
//   node tests/browser/mock_server.mjs --graph scene.json --ply instances.ply [--port 8080]
import { createServer } from 'node:http';
import { readFileSync } from 'node:fs';
import { extname, join, normalize } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';

const { values: opt } = parseArgs({
  options: { graph: { type: 'string' }, ply: { type: 'string' }, port: { type: 'string', default: '0' } },
});
if (!opt.graph) {
  console.error('usage: mock_server.mjs --graph scene.json [--ply instances.ply] [--port N]');
  process.exit(2);
}
const root = normalize(join(fileURLToPath(import.meta.url), '../../../web/dist'));
const exported = JSON.parse(readFileSync(opt.graph, 'utf8'));
const graph = {
  scene: exported.metadata?.scene ?? 'scene',
  encoder: exported.metadata?.text_encoder ?? '',
  bounds: exported.bounds,
  nodes: exported.nodes.map((n) => ({
    id: n.id, label: n.label, caption: n.caption, score: n.confidence, centre: n.centre, bbox: n.bbox,
    leaves: n.octree?.leaf_count ?? 0, points: n.vertex_count ?? 0,
  })),
  edges: exported.edges.map((e) => ({
    a: exported.nodes[e.i].id, b: exported.nodes[e.j].id, distance: e.distance, relations: e.relation,
  })),
  capabilities: { query: true, plan: true },
};
const leaves = new Map(exported.nodes.map((n) => [n.id, (n.leaves || []).flat()]));

function readPly(file) {
  const bytes = readFileSync(file);
  const end = bytes.indexOf('end_header\n') + 'end_header\n'.length;
  const header = bytes.subarray(0, end).toString('latin1');
  const count = Number(/element vertex (\d+)/.exec(header)[1]);
  const props = [...header.matchAll(/property (\w+) (\w+)/g)].map((m) => ({ type: m[1], name: m[2] }));
  const size = { float: 4, uchar: 1, int: 4 };
  const stride = props.reduce((s, p) => s + size[p.type], 0);
  const out = Buffer.alloc(4 + count * 19);
  out.writeUInt32LE(count, 0);
  for (let i = 0; i < count; i++) {
    let o = end + i * stride;
    const v = {};
    for (const p of props) {
      v[p.name] = p.type === 'float' ? bytes.readFloatLE(o) : p.type === 'uchar' ? bytes[o] : bytes.readInt32LE(o);
      o += size[p.type];
    }
    out.writeFloatLE(v.x, 4 + i * 12);
    out.writeFloatLE(v.y, 8 + i * 12);
    out.writeFloatLE(v.z, 12 + i * 12);
    out[4 + count * 12 + i * 3] = v.red;
    out[5 + count * 12 + i * 3] = v.green;
    out[6 + count * 12 + i * 3] = v.blue;
    out.writeInt32LE(v.instance ?? -1, 4 + count * 15 + i * 4);
  }
  return out;
}
const cloud = opt.ply ? readPly(opt.ply) : (() => {
  const b = Buffer.alloc(4);
  return b;
})();

function query(text) {
  const words = text.toLowerCase().split(/\s+/);
  const answers = graph.nodes
    .map((n) => ({ id: n.id, label: n.label, score: words.includes(n.label.toLowerCase().split(' ').pop()) ? 0.9 : 0.1 }))
    .sort((a, b) => b.score - a.score)
    .slice(0, 5);
  return { text, plan: { target: words[words.length - 1] }, answers, best: answers[0]?.score > 0.5 ? answers[0].id : null };
}

function plan(body) {
  let to = body.to;
  let goal = null;
  if (body.to_query) {
    goal = query(body.to_query).best;
    const n = graph.nodes.find((x) => x.id === goal);
    if (!n) return { found: false, path: [], length_m: 0, time_ms: 0.1, algorithm: 'astar', goal_node: null, message: 'no goal' };
    to = [n.centre[0], n.centre[1], body.from[2]];
  }
  const mid = [to[0], body.from[1], body.from[2]];
  const path = [body.from, mid, to];
  const len = Math.abs(to[0] - body.from[0]) + Math.abs(to[1] - body.from[1]);
  return { found: true, path, length_m: len, time_ms: 0.4, algorithm: body.algorithm || 'astar', goal_node: goal, message: '' };
}

const types = { '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8' };
const server = createServer((req, res) => {
  const url = new URL(req.url, 'http://x');
  const json = (code, body) => {
    res.writeHead(code, { 'Content-Type': 'application/json' });
    res.end(JSON.stringify(body));
  };
  const readBody = (fn) => {
    let data = '';
    req.on('data', (c) => (data += c));
    req.on('end', () => {
      try {
        json(200, fn(JSON.parse(data)));
      } catch (e) {
        json(400, { error: e.message });
      }
    });
  };
  if (url.pathname === '/api/graph') return json(200, graph);
  if (url.pathname === '/api/cloud') {
    res.writeHead(200, { 'Content-Type': 'application/octet-stream' });
    return res.end(cloud);
  }
  const m = /^\/api\/nodes\/(-?\d+)\/leaves$/.exec(url.pathname);
  if (m) return leaves.has(Number(m[1])) ? json(200, { id: Number(m[1]), boxes: leaves.get(Number(m[1])) }) : json(404, { error: 'unknown node' });
  if (url.pathname === '/api/query' && req.method === 'POST') return readBody((b) => query(b.text));
  if (url.pathname === '/api/plan' && req.method === 'POST') return readBody(plan);
  const file = normalize(join(root, url.pathname === '/' ? 'index.html' : url.pathname));
  if (!file.startsWith(root)) return json(403, { error: 'forbidden' });
  try {
    const body = readFileSync(file);
    res.writeHead(200, { 'Content-Type': types[extname(file)] || 'application/octet-stream' });
    res.end(body);
  } catch {
    json(404, { error: 'not found' });
  }
});
server.listen(Number(opt.port), '127.0.0.1', () => {
  console.log(`serving http://127.0.0.1:${server.address().port}/`);
});
