// The page's solve-time figures without cross-origin isolation (an iframe in a course page:
// the browser's ~100 µs clock, so the page charges its calibrated model at the level the
// clock's readings sum to: sim::runner::ClockScale) against the
// isolated page's (a 5 µs clock: solve by solve for the MPCs, the model for fast controllers),
// for every plant × controller, 1 s each. Issue goal: within 2× everywhere. Run by
// `cargo xtask bench` after it builds www/pkg; CP_XTASK names the xtask binary,
// CP_CONTROLLERS=a,b limits the controllers.
import { spawn } from 'node:child_process';
import { chromium } from 'playwright-core';
const XTASK = process.env.CP_XTASK;
const start = async (extra) => {
  const port = 20000 + Math.floor(Math.random() * 20000);
  const server = spawn(XTASK, ['serve', '--no-build', '--port', String(port), ...extra], { stdio: ['ignore', 'pipe', 'inherit'] });
  await new Promise((resolve) => server.stdout.on('data', (d) => { if (String(d).includes('http://')) resolve(); }));
  return { server, base: `http://127.0.0.1:${port}` };
};
const iso = await start([]);
const coarse = await start(['--no-isolation']);
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu'] });
// The catalogue from the module itself (which controllers drive which plant).
const catPage = await browser.newPage();
await catPage.goto(`${iso.base}/`);
const cat = await catPage.evaluate(async () => { const m = await import('/pkg/control_playground.js'); await m.default(); return m.catalog(); });
await catPage.close();
const scen = { 'triple-pendulum': 'regulate' };
const t0 = Date.now();
const only = process.env.CP_CONTROLLERS ? process.env.CP_CONTROLLERS.split(',') : null;
const bad = [];
console.log('solve-time estimate of the page without cross-origin isolation (coarse clock: calibrated model) against the isolated page (5 µs clock), p50 per run, 1 s of each plant × controller');
try {
  for (const c of cat.controllers) {
    if (only && !only.includes(c.id)) continue;
    for (const plant of c.plants) {
      const out = [];
      for (const srv of [iso, coarse]) {
        const page = await browser.newPage();
        const q = new URLSearchParams({ plant, controller: c.id, scenario: scen[plant] || 'step', 'sim.duration': '1', autorun: '1' });
        await page.goto(`${srv.base}/?${q}`);
        await page.waitForFunction(() => window.__app && (['done', 'stopped'].includes(window.__app.state) || window.__app.error), null, { timeout: 120000 });
        const r = await page.evaluate(() => ({ e: __app.error, st: __app.summary && __app.summary.metrics.solve_time, note: document.getElementById('timing-note').textContent }));
        await page.close();
        out.push(r);
      }
      const [a, b] = out;
      if (a.e || b.e) { console.log(`  ${plant.padEnd(16)} ${c.id.padEnd(15)} error: ${JSON.stringify(a.e || b.e).slice(0, 200)}`); continue; }
      const ratio = b.st.p50_us / a.st.p50_us;
      const off = !(ratio >= 0.5 && ratio <= 2);
      if (off) bad.push(`${plant}/${c.id}`);
      const how = (n) => (n.includes('wall clock') ? 'wall' : 'model');
      console.log(`  ${plant.padEnd(16)} ${c.id.padEnd(15)} isolated (${how(a.note)}) ${a.st.p50_us.toFixed(2).padStart(8)} µs, coarse (${how(b.note)}) ${b.st.p50_us.toFixed(2).padStart(8)} µs: ×${ratio.toFixed(2)}${off ? '  (outside 2×)' : ''}`);
    }
  }
} finally {
  console.log(`  ${bad.length} outside 2× (goal: none): ${bad.join(', ')}; ${((Date.now() - t0) / 1000).toFixed(0)} s`);
  await browser.close(); iso.server.kill(); coarse.server.kill();
}
