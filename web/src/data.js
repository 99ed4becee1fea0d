// Scene data: from the `octree-graph serve` API, or from the #og-data block of an export-html file.

/** Decodes the GET /api/cloud body: uint32 n, n×3 float32 xyz, n×3 uint8 rgb, n int32 node id. */
export function decodeCloud(buffer) {
  if (buffer.byteLength < 4) throw new Error('cloud: truncated header');
  const view = new DataView(buffer);
  const n = view.getUint32(0, true);
  const expected = 4 + n * 19;
  if (buffer.byteLength !== expected) {
    throw new Error(`cloud: ${buffer.byteLength} bytes, expected ${expected} for ${n} points`);
  }
  const positions = new Float32Array(n * 3);
  for (let i = 0; i < n * 3; i++) positions[i] = view.getFloat32(4 + i * 4, true);
  const colours = new Uint8Array(buffer.slice(4 + n * 12, 4 + n * 15));
  const ids = new Int32Array(n);
  const idOffset = 4 + n * 15;
  for (let i = 0; i < n; i++) ids[i] = view.getInt32(idOffset + i * 4, true);
  return { count: n, positions, colours, ids };
}

function base64ToBuffer(text) {
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  return bytes.buffer;
}

async function jsonOrError(response) {
  let body = null;
  try {
    body = await response.json();
  } catch {
    // keep null: reported below
  }
  if (!response.ok) {
    const message = body && body.error ? body.error : `${response.status} ${response.statusText}`;
    throw new Error(message);
  }
  if (body === null) throw new Error('the server answered with invalid JSON');
  return body;
}

/** Where the scene comes from: one object with graph, cloud, leaves(id), query(), plan(). */
export async function loadSource(doc = document) {
  const embedded = doc.getElementById('og-data');
  if (embedded) return embeddedSource(JSON.parse(embedded.textContent));
  return serverSource();
}

function embeddedSource(data) {
  if (!data || !data.graph) throw new Error('og-data: no graph');
  const graph = data.graph;
  graph.capabilities = { query: false, plan: false };
  const cloud = data.cloud ? decodeCloud(base64ToBuffer(data.cloud)) : null;
  const leaves = data.leaves || {};
  const unavailable = () => Promise.reject(new Error('queries and paths need octree-graph serve'));
  return {
    embedded: true,
    graph,
    cloud,
    leaves: async (id) => Float32Array.from(leaves[String(id)] || []),
    query: unavailable,
    plan: unavailable,
  };
}

async function serverSource() {
  const [graph, cloudBuffer] = await Promise.all([
    fetch('api/graph').then(jsonOrError),
    fetch('api/cloud').then(async (r) => {
      if (!r.ok) throw new Error(`cloud: ${r.status} ${r.statusText}`);
      return r.arrayBuffer();
    }),
  ]);
  const post = (path, body) =>
    fetch(path, {
      method: 'POST',
      headers: { 'Content-Type': 'application/json' },
      body: JSON.stringify(body),
    }).then(jsonOrError);
  return {
    embedded: false,
    graph,
    cloud: decodeCloud(cloudBuffer),
    leaves: async (id) => {
      const body = await fetch(`api/nodes/${id}/leaves`).then(jsonOrError);
      return Float32Array.from(body.boxes || []);
    },
    query: (text, topK = 5) => post('api/query', { text, top_k: topK }),
    plan: (request) => post('api/plan', request),
  };
}
