// The page as one self-contained HTML file that works opened from disk (file://): what
// `make dist` writes (tools/dist.mjs), and what the page writes itself for "Save as a demo
// file", with a record and its settings inside (issue 21, point 9). Pure string functions: the
// caller reads the files (node from www/, the served page by fetching them, the offline page
// from its own script elements).
//
// The wasm (base64), the wasm-bindgen glue, the worker and the stylesheet are inlined. From a
// file:// page nothing can be fetched, so the glue is given the wasm bytes, the worker is built
// from a blob (glue + worker code) and the page's module imports the glue from a blob too.

const IMPORT = /^import (\w+), \{([^}]*)\} from '\.\/pkg\/gyrokit\.js';$/m;
const LOCAL_IMPORT = /^import \{([^}]*)\} from '\.\/(\w+)\.js';$/gm;

/** The CSP of the offline page: inline scripts and blobs only, nothing fetched. */
const OFFLINE_CSP = "default-src 'none'; script-src 'unsafe-inline' blob: 'wasm-unsafe-eval'; worker-src blob:; "
  + "style-src 'unsafe-inline'; img-src data: blob:; connect-src blob:; object-src 'none'; base-uri 'none'; form-action 'none'";

/** The files of www/ the offline page is made of, given main.js's text: the page, its style,
 * the glue, the worker and each local module main.js imports. */
export function sourceFiles(mainSource) {
  const locals = [...mainSource.matchAll(LOCAL_IMPORT)].map((m) => `${m[2]}.js`);
  return ['index.html', 'style.css', 'main.js', 'worker.js', 'pkg/gyrokit.js', ...locals];
}

/** JSON inside <script type="application/json"> that cannot close the element. */
export const jsonScript = (id, value) =>
  `<script type="application/json" id="${id}">${JSON.stringify(value).replace(/<\//g, '<\\/')}</script>`;

/**
 * The offline page from the files of www/: `read(name)` gives each of sourceFiles' texts,
 * `wasmBase64` the wasm's bytes in base64. The page carries its own shell (`gyrokit-shell`),
 * from which it can write itself again with a record inside.
 */
export function offlineHtml(read, wasmBase64) {
  const glue = read('pkg/gyrokit.js');
  // The worker is a classic one (Chromium does not load module workers from blob: URLs of a
  // file:// page): the glue without its `export`s, then the worker code, whose imports are then
  // already in scope; only `init` needs the bytes.
  const classicGlue = glue
    .replace(/^export \{[^}]*\};?$/gm, '')
    .replace(/^export (function|class|const|let|async function) /gm, '$1 ')
    .replace(/import\.meta\.url/g, 'self.location.href');
  if (/^\s*(export|import)\b/m.test(classicGlue)) throw new Error('the glue has an import or export left');
  const worker = read('worker.js');
  const workerSource = worker.replace(IMPORT, (_, name) =>
    `const ${name} = () => __wbg_init({ module_or_path: Uint8Array.from(atob(self.GYROKIT_WASM), (c) => c.charCodeAt(0)) });`);
  if (workerSource === worker) throw new Error('worker.js: the pkg import line was not found');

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

  // The page's own modules beside main.js (imu.js, format.js, …), each from a blob.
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

  const shell = read('index.html')
    .replace(/<meta http-equiv="Content-Security-Policy"[^>]*>/s, `<meta http-equiv="Content-Security-Policy" content="${OFFLINE_CSP}">`)
    .replace('<link rel="stylesheet" href="style.css">', () => `<style>\n${read('style.css')}</style>`)
    .replace('<script type="module" src="main.js"></script>', '');
  const payload = [
    `<script type="text/plain" id="gyrokit-wasm">${wasmBase64}</script>`,
    jsonScript('gyrokit-glue', glue),
    jsonScript('gyrokit-classic-glue', classicGlue),
    jsonScript('gyrokit-worker', workerSource),
    ...locals.map(([module, source]) => jsonScript(`gyrokit-${module}`, source)),
    jsonScript('gyrokit-shell', shell),
    `<script type="module">\n${mainSource.replace(/<\/script/g, '<\\/script')}\n</script>`,
  ];
  return withPayload(shell, payload);
}

/** `shell` with the payload's script elements (texts) before its closing </body>. */
export function withPayload(shell, payload) {
  const end = shell.lastIndexOf('</body>');
  if (end < 0) throw new Error('index.html has no </body>');
  return `${shell.slice(0, end)}${payload.join('\n')}\n${shell.slice(end)}`;
}
