// `make dist`: dist/gyrokit.html, one self-contained file that works opened from disk (file://).
// The wasm (base64), the wasm-bindgen glue, the worker and the stylesheet are inlined. From a
// file:// page nothing can be fetched, so the glue is given the wasm bytes, the worker is built
// from a blob (glue + worker code) and the page's module imports the glue from a blob too.
//   node tools/dist.mjs            (after make build)
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

const www = fileURLToPath(new URL('../www/', import.meta.url));
const out = fileURLToPath(new URL('../dist/', import.meta.url));
const read = (name) => readFileSync(`${www}${name}`, 'utf8');

const glue = read('pkg/gyrokit.js');
const wasm = readFileSync(`${www}pkg/gyrokit_bg.wasm`).toString('base64');
const IMPORT = /^import (\w+), \{([^}]*)\} from '\.\/pkg\/gyrokit\.js';$/m;

// The worker is a classic one (Chromium does not load module workers from blob: URLs of a
// file:// page): the glue without its `export`s, then the worker code, whose imports are then
// already in scope; only `init` needs the bytes.
const classicGlue = glue
  .replace(/^export \{[^}]*\};?$/gm, '')
  .replace(/^export (function|class|const|let|async function) /gm, '$1 ')
  .replace(/import\.meta\.url/g, 'self.location.href');
if (/^\s*(export|import)\b/m.test(classicGlue)) throw new Error('the glue has an import or export left');
const workerSource = read('worker.js').replace(IMPORT, (_, name) =>
  `const ${name} = () => __wbg_init({ module_or_path: Uint8Array.from(atob(self.GYROKIT_WASM), (c) => c.charCodeAt(0)) });`);
if (workerSource === read('worker.js')) throw new Error('worker.js: the pkg import line was not found');

// The page's module: the glue from a blob, the worker from a blob with the wasm handed over.
let mainSource = read('main.js');
const mainImport = mainSource.match(IMPORT);
if (!mainImport) throw new Error('main.js: the pkg import line was not found');
mainSource = mainSource
  .replace(IMPORT, () => [
    'const GYROKIT_WASM = document.getElementById(\'gyrokit-wasm\').textContent;',
    'const GYROKIT_GLUE = JSON.parse(document.getElementById(\'gyrokit-glue\').textContent);',
    'const GYROKIT_WORKER = JSON.parse(document.getElementById(\'gyrokit-worker\').textContent);',
    'const glue = await import(URL.createObjectURL(new Blob([GYROKIT_GLUE], { type: \'text/javascript\' })));',
    `const { ${mainImport[2].trim()} } = glue;`,
    `const ${mainImport[1]} = () => glue.default({ module_or_path: Uint8Array.from(atob(GYROKIT_WASM), (c) => c.charCodeAt(0)) });`,
    'const GYROKIT_CLASSIC_GLUE = JSON.parse(document.getElementById(\'gyrokit-classic-glue\').textContent);',
    'const workerUrl = URL.createObjectURL(new Blob([`self.GYROKIT_WASM = ${JSON.stringify(GYROKIT_WASM)};\\n`, GYROKIT_CLASSIC_GLUE, \'\\n\', GYROKIT_WORKER], { type: \'text/javascript\' }));',
  ].join('\n'))
  .replace("new Worker(new URL('./worker.js', import.meta.url), { type: 'module' })",
    'new Worker(workerUrl)');
if (!mainSource.includes('new Worker(workerUrl)')) throw new Error('main.js: the worker construction was not found');

// The page's own modules beside main.js (imu.js: the import step's checks), each from a blob.
const LOCAL_IMPORT = /^import \{([^}]*)\} from '\.\/(\w+)\.js';$/gm;
const locals = [];
mainSource = mainSource.replace(LOCAL_IMPORT, (_, names, module) => {
  const source = read(`${module}.js`);
  if (/^\s*import\b/m.test(source)) throw new Error(`${module}.js: a module the page inlines may not import`);
  locals.push([module, source]);
  return [
    `const ${module}Module = await import(URL.createObjectURL(new Blob([JSON.parse(document.getElementById('gyrokit-${module}').textContent)], { type: 'text/javascript' })));`,
    `const { ${names.trim()} } = ${module}Module;`,
  ].join('\n');
});
if (/^import\b/m.test(mainSource)) throw new Error('main.js: an import the single file cannot serve is left');

// JSON inside <script type="application/json"> must not close the element.
const jsonScript = (id, text) =>
  `<script type="application/json" id="${id}">${JSON.stringify(text).replace(/<\//g, '<\\/')}</script>`;

let html = read('index.html')
  .replace(/<meta http-equiv="Content-Security-Policy"[^>]*>/s,
    `<meta http-equiv="Content-Security-Policy" content="default-src 'none'; script-src 'unsafe-inline' blob: 'wasm-unsafe-eval'; worker-src blob:; style-src 'unsafe-inline'; img-src data: blob:; connect-src blob:; object-src 'none'; base-uri 'none'; form-action 'none'">`)
  .replace('<link rel="stylesheet" href="style.css">', `<style>\n${read('style.css')}</style>`)
  .replace('<script type="module" src="main.js"></script>', '');
const payload = [
  `<script type="text/plain" id="gyrokit-wasm">${wasm}</script>`,
  jsonScript('gyrokit-glue', glue),
  jsonScript('gyrokit-classic-glue', classicGlue),
  jsonScript('gyrokit-worker', workerSource),
  ...locals.map(([module, source]) => jsonScript(`gyrokit-${module}`, source)),
  `<script type="module">\n${mainSource.replace(/<\/script/g, '<\\/script')}\n</script>`,
].join('\n');
html = html.replace('</body>', `${payload}\n</body>`);
mkdirSync(out, { recursive: true });
writeFileSync(`${out}gyrokit.html`, html);
console.log(`wrote dist/gyrokit.html (${(html.length / 1024 / 1024).toFixed(1)} MiB)`);
