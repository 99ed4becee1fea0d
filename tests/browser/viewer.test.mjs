// The viewer against the real `octree-graph serve`: load, query, plan by clicks and by query, errors.
// Run by CTest (tests/browser/CMakeLists.txt) with OG_CLI, OG_DATA_DIR and OG_BROWSER_WORK set.
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { after, before, test } from 'node:test';
import { launch, makeScene, postJson, settings, startServer, waitReady } from './harness.mjs';

let s;
let server;
let browser;
let page;
let graph;

before(async () => {
  s = settings();
  const scene = makeScene(s, join(s.work, 'scene'));
  server = await startServer(s.cli, ['serve', scene.ogx, '--cloud', scene.ply, '--port', '0', '--data', s.data]);
  graph = await (await fetch(`${server.url}api/graph`)).json();
  browser = await launch(s);
  page = browser.page;
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

const shot = (name) => page.screenshot({ path: join(s.work, name) });
const viewer = (fn, arg) => page.evaluate(fn, arg);

/** A class to ask for: an object (not wall/floor/ceiling) present in the scene. */
function objectLabel() {
  const structural = /\b(wall|floor|ceiling|door|window)\b/;
  const labels = graph.nodes.map((n) => n.label).filter((l) => !structural.test(l));
  assert.ok(labels.length > 0, 'the scene has objects');
  return labels[0];
}

test('the page loads the graph, the cloud and the node list', async () => {
  await page.goto(server.url);
  await waitReady(page);
  assert.equal(await viewer(() => ogViewer.mode()), 'serve');
  assert.equal(await viewer(() => ogViewer.error()), null);
  assert.equal(await viewer(() => ogViewer.webgl()), true);
  assert.equal(await viewer(() => ogViewer.nodeCount()), graph.nodes.length);
  assert.deepEqual(await viewer(() => ogViewer.listedNodes()), graph.nodes.map((n) => n.id).sort((a, b) => a - b));
  assert.equal(await page.locator('[data-testid=node-item]').count(), graph.nodes.length);
  assert.equal(await page.locator('[data-testid=node-label]').count(), graph.nodes.length);
  assert.ok((await viewer(() => ogViewer.cloudPoints())) > 1000);
  assert.ok((await viewer(() => ogViewer.frames())) > 0);
  assert.match(await page.locator('[data-testid=scene-name]').innerText(), new RegExp(`${graph.nodes.length} nodes`));
  assert.equal(await page.locator('[data-testid=query-input]').isEnabled(), true);
  assert.equal(await page.locator('[data-testid=embedded-hint]').isVisible(), false);
  await shot('viewer-loaded.png');
  assert.deepEqual(browser.problems, []);
});

test('the node search filters the list and a click highlights the node', async () => {
  const label = objectLabel();
  await page.fill('[data-testid=node-search]', label);
  const expected = graph.nodes.filter((n) => `${n.label} ${n.caption} #${n.id}`.toLowerCase().includes(label.toLowerCase()));
  assert.deepEqual(await viewer(() => ogViewer.listedNodes()), expected.map((n) => n.id).sort((a, b) => a - b));
  assert.match(await page.locator('[data-testid=node-count]').innerText(), new RegExp(`${expected.length} of ${graph.nodes.length}`));
  const first = page.locator('[data-testid=node-item]:visible').first();
  const id = Number(await first.getAttribute('data-id'));
  await first.click();
  assert.equal(await viewer(() => ogViewer.highlighted()), id);
  assert.match(await page.locator('[data-testid=node-details]').innerText(), new RegExp(`#${id}\\b`));
  await page.fill('[data-testid=node-search]', '');
  assert.equal((await viewer(() => ogViewer.listedNodes())).length, graph.nodes.length);
  // Layers: leaves come from GET /api/nodes/{id}/leaves, as many boxes as the graph reports.
  await page.check('[data-testid=layer-leaves]');
  const leaves = graph.nodes.reduce((sum, n) => sum + n.leaves, 0);
  await page.waitForFunction((n) => ogViewer.leafBoxes() === n, leaves);
  await page.check('[data-testid=layer-edges]');
  assert.ok((await viewer(() => ogViewer.edgeLabelsShown())) > 0);
  await shot('viewer-leaves-edges.png');
  await page.uncheck('[data-testid=layer-leaves]');
  await page.uncheck('[data-testid=layer-edges]');
  await page.keyboard.press('Escape');
  assert.equal(await viewer(() => ogViewer.highlighted()), null);
});

test('a typed query highlights the answer the API gives as best', async () => {
  const text = `the ${objectLabel()}`;
  const api = await postJson(`${server.url}api/query`, { text, top_k: 5 });
  assert.equal(api.status, 200);
  assert.notEqual(api.body.best, null);
  await page.fill('[data-testid=query-input]', text);
  await page.press('[data-testid=query-input]', 'Enter');
  await page.waitForFunction(() => ogViewer.best() !== undefined && !ogViewer.busy());
  assert.equal(await viewer(() => ogViewer.highlighted()), api.body.best);
  assert.deepEqual(await viewer(() => ogViewer.answers()), api.body.answers.map((a) => a.id));
  assert.equal(await page.locator('[data-testid=answer]').count(), api.body.answers.length);
  assert.equal(Number(await page.locator('[data-testid=answer].best').getAttribute('data-id')), api.body.best);
  assert.ok((await page.locator('[data-testid=plan-step]').count()) >= 1);
  assert.match(await page.locator('[data-testid=query-status]').innerText(), new RegExp(`#${api.body.best}\\b`));
  assert.match(await page.locator(`[data-testid=node-label][data-id="${api.body.best}"]`).getAttribute('class'), /\bhl\b/);
  await shot('viewer-query.png');
});

/** Floor points inside the scene that show in the current view, with their page coordinates. */
async function visibleFloorPoints() {
  const b = graph.bounds;
  const z = await viewer(() => ogViewer.floorZ());
  const points = [];
  for (let i = 1; i < 6; i++) {
    for (let j = 1; j < 6; j++) {
      const p = [b.min[0] + ((b.max[0] - b.min[0]) * i) / 6, b.min[1] + ((b.max[1] - b.min[1]) * j) / 6, z];
      const screen = await viewer((q) => ogViewer.project(q), p);
      if (screen.visible) points.push({ p, screen });
    }
  }
  return points;
}

test('two floor clicks plan a path that is drawn with its length and time', async () => {
  await viewer(() => ogViewer.resetView());
  const candidates = await visibleFloorPoints();
  // The farthest pair the planner connects (asked from the API first: a partial scan leaves
  // separate free regions).
  const pairs = [];
  for (const a of candidates) for (const b of candidates) if (a !== b) pairs.push([a, b, Math.hypot(a.p[0] - b.p[0], a.p[1] - b.p[1])]);
  pairs.sort((x, y) => y[2] - x[2]);
  let chosen = null;
  for (const [a, b] of pairs) {
    const r = await postJson(`${server.url}api/plan`, { from: a.p, to: b.p });
    if (r.status === 200 && r.body.found && r.body.path.length > 1) {
      chosen = [a, b];
      break;
    }
  }
  assert.ok(chosen, 'some pair of floor points is connected');
  await page.click('[data-testid=path-pick]');
  assert.equal(await viewer(() => ogViewer.picking()), true);
  await page.mouse.click(chosen[0].screen.x, chosen[0].screen.y);
  await page.waitForFunction(() => ogViewer.pathEnds().start !== null);
  await page.mouse.click(chosen[1].screen.x, chosen[1].screen.y);
  await page.waitForFunction(() => ogViewer.pathInfo() !== null && !ogViewer.busy());
  const ends = await viewer(() => ogViewer.pathEnds());
  // The clicked points are the chosen ones, to the precision of a pixel.
  for (let k = 0; k < 2; k++) {
    assert.ok(Math.hypot(ends.start[k] - chosen[0].p[k], ends.goal[k] - chosen[1].p[k]) < 0.1);
  }
  const info = await viewer(() => ogViewer.pathInfo());
  const api = await postJson(`${server.url}api/plan`, { from: ends.start, to: ends.goal, algorithm: 'astar' });
  assert.equal(info.found, true);
  assert.ok(info.points > 1);
  assert.equal(info.points, api.body.path.length);
  assert.equal(info.length_m, api.body.length_m);
  assert.equal(await page.locator('[data-testid=path-length-m]').innerText(), `${api.body.length_m.toFixed(2)} m`);
  assert.match(await page.locator('[data-testid=path-length]').innerText(), / ms · A\* · \d+ waypoints/);
  await shot('viewer-path-clicks.png');
});

test('a start point and a goal query plan a path to the object the query finds', async () => {
  await page.click('[data-testid=path-clear]');
  assert.equal(await viewer(() => ogViewer.pathPoints()), 0);
  const candidates = await visibleFloorPoints();
  const text = objectLabel();
  let start = null;
  let api = null;
  for (const c of candidates) {
    const r = await postJson(`${server.url}api/plan`, { from: c.p, to_query: text });
    if (r.status === 200 && r.body.found) {
      start = c;
      break;
    }
  }
  assert.ok(start, `some floor point has a path to '${text}'`);
  await page.click('[data-testid=path-pick]');
  await page.mouse.click(start.screen.x, start.screen.y);
  await page.waitForFunction(() => ogViewer.pathEnds().start !== null);
  await page.fill('[data-testid=plan-goal]', text);
  await page.click('[data-testid=plan-go]');
  await page.waitForFunction(() => ogViewer.pathInfo() !== null && !ogViewer.busy());
  const ends = await viewer(() => ogViewer.pathEnds());
  api = await postJson(`${server.url}api/plan`, { from: ends.start, to_query: text, algorithm: 'astar' });
  const info = await viewer(() => ogViewer.pathInfo());
  assert.equal(info.found, true);
  assert.equal(info.goal_node, api.body.goal_node);
  assert.notEqual(info.goal_node, null);
  assert.equal(info.points, api.body.path.length);
  assert.ok(info.points > 1);
  assert.equal(await viewer(() => ogViewer.highlighted()), api.body.goal_node);
  assert.equal(await page.locator('[data-testid=path-length-m]').innerText(), `${api.body.length_m.toFixed(2)} m`);
  await page.check('[data-testid=layer-edges]');
  await shot('viewer-path-query.png');
  await page.uncheck('[data-testid=layer-edges]');
  assert.deepEqual(browser.problems, []);
});

test('errors from the server show in the panels and the viewer keeps working', async () => {
  const b = graph.bounds;
  const far = [b.max[0] + 50, b.max[1] + 50, b.min[2]];
  await viewer((p) => ogViewer.app.plan({ from: p, to: p }), far);
  const status = page.locator('[data-testid=path-status]');
  assert.equal(await status.getAttribute('class'), 'status error');
  const api = await postJson(`${server.url}api/plan`, { from: far, to: far });
  assert.equal(api.status, 400);
  assert.equal(await status.innerText(), api.body.error);
  assert.equal(await viewer(() => ogViewer.pathPoints()), 0);

  await page.fill('[data-testid=query-input]', '   ');
  await page.press('[data-testid=query-input]', 'Enter');
  assert.equal(await page.locator('[data-testid=query-status]').getAttribute('class'), 'status error');

  const text = objectLabel();
  const again = await postJson(`${server.url}api/query`, { text, top_k: 5 });
  await page.keyboard.press('Escape');
  assert.equal(await viewer(() => ogViewer.highlighted()), null);
  await page.fill('[data-testid=query-input]', text);
  await page.click('[data-testid=query-submit]');
  await page.waitForFunction((best) => ogViewer.highlighted() === best && !ogViewer.busy(), again.body.best);
});
