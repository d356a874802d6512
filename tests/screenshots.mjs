// The documentation's screenshots, each from a real run in headless Chromium: the start page,
// a 15-variant experiment, the phone and a course page embedding a run in an iframe (from
// another origin). Run by `cargo xtask screenshots` after it builds www/pkg; CP_XTASK names
// the xtask binary, CP_DOCS the docs folder the PNGs go to (docs/screenshots/).
import { spawn } from 'node:child_process';
import { createServer } from 'node:http';
import { mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { chromium } from 'playwright-core';

const out = join(process.env.CP_DOCS, 'screenshots');
mkdirSync(out, { recursive: true });
const port = 20000 + Math.floor(Math.random() * 20000);
const server = spawn(process.env.CP_XTASK, ['serve', '--no-build', '--port', String(port)], { stdio: ['ignore', 'pipe', 'inherit'] });
await new Promise((resolve) => server.stdout.on('data', (d) => { if (String(d).includes('http://')) resolve(); }));
const base = `http://127.0.0.1:${port}`;
// The course page: another origin on loopback (Chromium refuses a loopback frame in a
// public page, as it should; a real course site and playground are both public).
const embed = `${base}/?experiment=paper4-pid-vs-mpc&amp;sim.duration=20&amp;embed=1&amp;autorun=1`;
const course = createServer((req, res) => {
  res.writeHead(200, { 'content-type': 'text/html; charset=utf-8' });
  res.end(`<!doctype html><html lang="en"><title>Week 5: MPC</title><body style="font-family:system-ui,sans-serif;max-width:1000px;margin:20px auto;color:#1d2330">
<h1 style="font-size:22px">Week 5: constrained MPC on a soft joint</h1>
<p>Run the thesis's MPC against a PID on the pneumatic joint, then change <code>controller.slew_max</code> in the full playground and compare the pressures.</p>
<iframe src="${embed}" width="960" height="760" title="Control Playground: the soft joint's PID against its MPC" loading="lazy" style="border:1px solid #d9dde5;border-radius:8px;max-width:100%"></iframe>
</body></html>`);
});
await new Promise((ok) => course.listen(0, '127.0.0.1', ok));
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'] });
const done = (page, timeout = 300000) => page.waitForFunction(() => window.__app && (['done', 'idle'].includes(window.__app.state) || window.__app.error), null, { timeout });
try {
  const shots = [
    ['start.png', { width: 1366, height: 900 }, 1, '/'],
    ['experiment-15-variants.png', { width: 1366, height: 1400 }, 1, '/?experiment=paper1-fig4&sim.duration=4&sim.timing=iterations&autorun=1'],
    ['phone.png', { width: 390, height: 844 }, 3, '/?experiment=paper3-line&autorun=1'],
  ];
  for (const [name, viewport, deviceScaleFactor, link] of shots) {
    const context = await browser.newContext({ viewport, deviceScaleFactor });
    const page = await context.newPage();
    await page.goto(base + link);
    await done(page);
    if (link.includes('autorun')) await page.waitForFunction(() => __app.state === 'done' || __app.error, null, { timeout: 300000 });
    await page.waitForTimeout(300);
    await page.screenshot({ path: join(out, name) });
    console.log(`${name}: ${link}`);
    await context.close();
  }
  const context = await browser.newContext({ viewport: { width: 1100, height: 980 } });
  const page = await context.newPage();
  await page.goto(`http://localhost:${course.address().port}/week5.html`);
  const frame = await (await page.waitForSelector('iframe')).contentFrame();
  await frame.waitForFunction(() => window.__app && (window.__app.state === 'done' || window.__app.error), null, { timeout: 300000 });
  await page.waitForTimeout(300);
  await page.screenshot({ path: join(out, 'course-page-iframe.png') });
  console.log(`course-page-iframe.png: ${embed.replace(/&amp;/g, '&')} in a page on another origin`);
  await context.close();
} finally {
  await browser.close();
  server.kill();
  course.close();
}
