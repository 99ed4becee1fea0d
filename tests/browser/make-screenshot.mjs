// Makes docs/img/viewer.png (1280×800): a synthetic scene in `octree-graph serve`, a query, a path
// from a floor point to the object it finds, node labels on. Not part of the test run:
//   scripts/build-web
//   OG_CLI=build/test/apps/octree-graph/octree-graph node tests/browser/make-screenshot.mjs \
//     [--out docs/img/viewer.png] [--preset medium] [--seed 1] [--query "the couch"]
import { copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { parseArgs } from 'node:util';
import { launch, makeScene, postJson, repo, settings, startServer, waitReady } from './harness.mjs';

const { values: opt } = parseArgs({
  options: {
    out: { type: 'string', default: join(repo, 'docs/img/viewer.png') },
    preset: { type: 'string', default: 'medium' },
    seed: { type: 'string', default: '1' },
    frames: { type: 'string', default: '60' },
    query: { type: 'string' },
  },
});

const s = settings();
const scene = makeScene(s, join(s.work, 'screenshot-scene'), { preset: opt.preset, seed: Number(opt.seed), frames: Number(opt.frames) });
const server = await startServer(s.cli, ['serve', scene.ogx, '--cloud', scene.ply, '--port', '0', '--data', s.data]);
const browser = await launch(s, { width: 1280, height: 800 });
try {
  const { page } = browser;
  const graph = await (await fetch(`${server.url}api/graph`)).json();
  const structural = /\b(wall|floor|ceiling|door|window)\b/;
  const objects = graph.nodes.filter((n) => !structural.test(n.label));
  const text = opt.query ?? `the ${[...objects].sort((a, b) => b.points - a.points)[0].label}`;
  await page.goto(server.url);
  await waitReady(page);

  await page.fill('[data-testid=query-input]', text);
  await page.press('[data-testid=query-input]', 'Enter');
  await page.waitForFunction(() => ogViewer.best() !== undefined && !ogViewer.busy());

  // A start on the floor, as far from the goal as the planner allows.
  const z = await page.evaluate(() => ogViewer.floorZ());
  const b = graph.bounds;
  const starts = [];
  for (let i = 1; i < 8; i++) {
    for (let j = 1; j < 8; j++) starts.push([b.min[0] + ((b.max[0] - b.min[0]) * i) / 8, b.min[1] + ((b.max[1] - b.min[1]) * j) / 8, z]);
  }
  let best = null;
  for (const from of starts) {
    const r = await postJson(`${server.url}api/plan`, { from, to_query: text });
    if (r.status === 200 && r.body.found && (!best || r.body.length_m > best.length)) best = { from, length: r.body.length_m };
  }
  if (!best) throw new Error(`no floor point has a path to '${text}'`);
  await page.evaluate(() => ogViewer.resetView());
  await page.click('[data-testid=path-pick]');
  const p = await page.evaluate((q) => ogViewer.project(q), best.from);
  await page.mouse.click(p.x, p.y);
  await page.fill('[data-testid=plan-goal]', text);
  await page.click('[data-testid=plan-go]');
  await page.waitForFunction(() => ogViewer.pathPoints() > 1 && !ogViewer.busy());
  await page.mouse.move(5, 795);
  await page.waitForTimeout(500);
  mkdirSync(dirname(resolve(opt.out)), { recursive: true });
  const shot = join(s.work, 'viewer.png');
  await page.screenshot({ path: shot });
  copyFileSync(shot, opt.out);
  const info = await page.evaluate(() => ogViewer.pathInfo());
  console.log(`${opt.out}: '${text}' → node ${info.goal_node}, path ${info.length_m.toFixed(2)} m, ${info.points} points`);
} finally {
  await browser.close();
  await server.stop();
}
