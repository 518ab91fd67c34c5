// `make dist`: dist/gyrokit.html, one self-contained file that works opened from disk (file://).
// How it is made is www/offline.js's, which the page also uses to write a demo file of the
// user's own record.
//   node tools/dist.mjs            (after make build)
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { offlineHtml } from '../www/offline.js';

const www = fileURLToPath(new URL('../www/', import.meta.url));
const out = fileURLToPath(new URL('../dist/', import.meta.url));
const read = (name) => readFileSync(`${www}${name}`, 'utf8');

const html = offlineHtml(read, readFileSync(`${www}pkg/gyrokit_bg.wasm`).toString('base64'));
mkdirSync(out, { recursive: true });
writeFileSync(`${out}gyrokit.html`, html);
console.log(`wrote dist/gyrokit.html (${(html.length / 1024 / 1024).toFixed(1)} MiB)`);
