// An hour at 1 kHz in the page, downloaded: the worker writes the run's CSV in parts into a
// file of the origin-private file system (1.25 GB: over V8's longest string and what this
// Chromium can read back of a Blob), the page saves it; every line is counted. Run by
// `cargo xtask bench` after it builds www/pkg; CP_XTASK names the xtask binary.
import { spawn } from 'node:child_process';
import { createReadStream, statSync } from 'node:fs';
import { chromium } from 'playwright-core';
const port = 20000 + Math.floor(Math.random() * 20000);
const server = spawn(process.env.CP_XTASK, ['serve', '--no-build', '--port', String(port)], { stdio: ['ignore', 'pipe', 'inherit'] });
await new Promise((resolve) => server.stdout.on('data', (d) => { if (String(d).includes('http://')) resolve(); }));
const browser = await chromium.launch({ executablePath: '/usr/bin/chromium', args: ['--no-sandbox', '--disable-gpu'] });
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  await page.goto(`http://127.0.0.1:${port}/?plant=direct-drive&controller=ctc-pd&scenario=multi-step&sim.duration=3600&sim.control_period=0.001&autorun=1`);
  await page.waitForFunction(() => window.__app && (window.__app.state === 'done' || window.__app.error), null, { timeout: 600000 });
  const mem = await page.evaluate(() => __app.memory);
  console.log(`an hour at 1 kHz in the page: ${mem.samples} samples, worker ${(mem.worker / 2 ** 20).toFixed(0)} MB (${(mem.worker / mem.samples).toFixed(0)} B/sample), page wasm ${(mem.page / 2 ** 20).toFixed(1)} MB, JS heap ${(mem.heap / 2 ** 20).toFixed(1)} MB`);
  for (const format of ['csv', 'json']) {
    const t0 = Date.now();
    const [dl] = await Promise.all([page.waitForEvent('download', { timeout: 900000 }), page.click(`#dl-${format}`)]);
    const file = await dl.path();
    const s = (Date.now() - t0) / 1000;
    let lines = 0, last = '';
    await new Promise((resolve, reject) => createReadStream(file).on('data', (b) => {
      for (let i = b.indexOf(10); i >= 0; i = b.indexOf(10, i + 1)) lines++;
      last = (last + b.subarray(Math.max(0, b.length - 2000)).toString()).slice(-2000);
    }).on('end', resolve).on('error', reject));
    const mb = statSync(file).size / 2 ** 20;
    const ex = await page.evaluate(() => __app.exported);
    const ok = format === 'csv' ? lines === mem.samples + 1 && /^3600,/.test(last.trimEnd().split('\n').pop()) : last.trimEnd().endsWith('}');
    console.log(`  ${format}: ${mb.toFixed(0)} MB in ${s.toFixed(1)} s, ${ex.parts} parts, ${ex.file ? 'through a private file' : 'by message'}${format === 'csv' ? `, ${lines} lines` : ''} (${ok ? 'every sample' : 'INCOMPLETE'})`);
    await dl.delete();
  }
} finally {
  await browser.close();
  server.kill();
}
