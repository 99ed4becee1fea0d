// Shared helpers of the browser tests: the CLI, a scene, `octree-graph serve`, headless Chromium.
import { spawn, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

export const repo = resolve(dirname(fileURLToPath(import.meta.url)), '../..');
const require = createRequire(join(repo, 'web/package.json'));
const { chromium } = require('playwright-core');

/** Settings from the environment CTest sets (OG_CLI, OG_DATA_DIR, OG_BROWSER_WORK, OG_CHROMIUM). */
export function settings() {
  const cli = process.env.OG_CLI;
  if (!cli || !existsSync(cli)) throw new Error(`OG_CLI must name the octree-graph binary (got '${cli ?? ''}')`);
  const work = resolve(process.env.OG_BROWSER_WORK || join(repo, 'build/browser-work'));
  mkdirSync(work, { recursive: true });
  return {
    cli,
    data: process.env.OG_DATA_DIR || join(repo, '../shared/data'),
    work,
    chromium: process.env.OG_CHROMIUM || '/usr/bin/chromium',
  };
}

/** Runs the CLI with ARGS; throws with its stderr when it fails. */
export function runCli(cli, args) {
  const r = spawnSync(cli, args, { encoding: 'utf8', maxBuffer: 64 << 20 });
  if (r.status !== 0) {
    throw new Error(`octree-graph ${args.join(' ')} exited ${r.status}:\n${r.stderr}${r.stdout}`);
  }
  return r.stdout;
}

/** A small synthetic scene (synth small + build) under DIR: returns {ogx, ply}. */
export function makeScene(s, dir, { seed = 1, frames = 20, preset = 'small' } = {}) {
  rmSync(dir, { recursive: true, force: true });
  mkdirSync(dir, { recursive: true });
  const scan = join(dir, 'scan');
  const out = join(dir, 'out');
  const config = join(dir, 'synth.json');
  writeFileSync(config, JSON.stringify({ write_mesh: false, cloud_spacing: 0.03 }));
  runCli(s.cli, ['synth', '--preset', preset, '--seed', String(seed), '--frames', String(frames),
    '--config', config, '--data', s.data, '--out', scan, '-q']);
  runCli(s.cli, ['build', scan, '--stride', '1', '--data', s.data, '--out', out, '-q']);
  return { ogx: join(out, 'scene.ogx'), ply: join(out, 'instances.ply') };
}

/** Starts a server process that prints `serving http://HOST:PORT/`; resolves {url, proc, stop()}. */
export function startServer(command, args, { timeoutMs = 60000 } = {}) {
  return new Promise((resolveStart, reject) => {
    const proc = spawn(command, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    let out = '';
    let err = '';
    const timer = setTimeout(() => {
      proc.kill('SIGKILL');
      reject(new Error(`server did not start in ${timeoutMs} ms:\n${out}${err}`));
    }, timeoutMs);
    proc.stderr.on('data', (d) => (err += d));
    proc.stdout.on('data', (d) => {
      out += d;
      const m = /serving (http:\/\/\S+?)\/?\s*$/m.exec(out);
      if (m) {
        clearTimeout(timer);
        const stop = () =>
          new Promise((done) => {
            if (proc.exitCode !== null) return done(proc.exitCode);
            proc.once('exit', (code, signal) => done(code ?? signal));
            proc.kill('SIGTERM');
          });
        resolveStart({ url: `${m[1]}/`, proc, stop, log: () => out + err });
      }
    });
    proc.on('exit', (code) => {
      clearTimeout(timer);
      reject(new Error(`server exited ${code} before serving:\n${out}${err}`));
    });
  });
}

/** Headless Chromium with a fresh profile; records console errors and page errors. */
export async function launch(s, { width = 1280, height = 800 } = {}) {
  const profile = mkdtempSync(join(s.work, 'chromium-profile-'));
  const context = await chromium.launchPersistentContext(profile, {
    executablePath: s.chromium,
    headless: true,
    viewport: { width, height },
    args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
      '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  const page = context.pages()[0] ?? (await context.newPage());
  const problems = [];
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('console', (m) => {
    if (m.type() === 'error') problems.push(`console error: ${m.text()}`);
  });
  const close = async () => {
    await context.close();
    rmSync(profile, { recursive: true, force: true });
  };
  return { context, page, problems, close };
}

/** Waits for window.ogViewer.ready; throws the viewer's own error if loading failed. */
export async function waitReady(page) {
  await page.waitForFunction(() => window.ogViewer !== undefined);
  await page.evaluate(() => window.ogViewer.ready);
}

/** POSTs JSON to the server and returns {status, body}. */
export async function postJson(url, body) {
  const r = await fetch(url, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) });
  return { status: r.status, body: await r.json() };
}
