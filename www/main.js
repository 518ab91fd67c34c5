// The main thread: takes the user's file, asks the worker to compute, draws what comes back.
// The page reports where it is on <body data-state>: idle, working, done, error; when done,
// window.gyrokit.report holds what is shown and window.gyrokit.settings what produced it.

const worker = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
const pending = new Map();
let nextId = 1;

const coreReady = new Promise((resolve, reject) => {
  worker.addEventListener('message', ({ data }) => {
    if (data.type === 'ready') resolve();
    else if (data.type === 'fatal') reject(new Error(data.error));
  });
});

worker.addEventListener('message', ({ data }) => {
  const call = pending.get(data.id);
  if (!call) return;
  if (data.progress) {
    call.onProgress?.(data.progress);
    return;
  }
  pending.delete(data.id);
  if (data.ok) call.resolve(data.result);
  else call.reject(new Error(data.error));
});

worker.addEventListener('error', (event) => {
  showError(`The computation worker failed: ${event.message ?? 'unknown error'}`);
});

/** Sends one request to the worker; resolves with its result or rejects with its error. */
function callWorker(op, args, { transfer = [], onProgress } = {}) {
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve, reject, onProgress });
    worker.postMessage({ id, op, args }, transfer);
  });
}

const $ = (id) => document.getElementById(id);

function setState(state) {
  document.body.dataset.state = state;
}

function showStatus(text) {
  $('status').textContent = text;
}

function showError(text) {
  const box = $('error');
  box.textContent = text;
  box.hidden = false;
  setState('error');
}

/** Reads a File (or Blob with a name) and shows the statistics of its columns. */
async function loadFile(file) {
  setState('working');
  $('error').hidden = true;
  showStatus(`Reading ${file.name} (${formatBytes(file.size)})…`);
  try {
    await coreReady;
    const settings = { source: { name: file.name, bytes: file.size }, csv: {} };
    const onProgress = ({ done, total }) => {
      const percent = total > 0 ? Math.round((100 * done) / total) : 100;
      showStatus(`Reading ${file.name}: ${percent} % of ${formatBytes(total)}…`);
      $('progress').value = percent;
    };
    $('progress').hidden = false;
    $('progress').value = 0;
    const table = await callWorker('load', { file, options: settings.csv }, { onProgress })
      .finally(() => {
        $('progress').hidden = true;
      });
    const report = { table };
    render(report, settings);
    window.gyrokit.report = report;
    window.gyrokit.settings = settings;
    showStatus(`${file.name}: ${table.rows} rows, ${table.columns.length} columns.`);
    setState('done');
  } catch (error) {
    // What was shown before stays shown; only the message and the state change.
    showStatus(`${file.name} could not be read.`);
    showError(`${file.name}: ${error.message}`);
  }
}

function render(report, settings) {
  const { table } = report;
  const rate = table.sampleRate == null ? 'not detected' : `${formatNumber(table.sampleRate)} Hz`;
  const time = table.timeColumn == null ? 'none' : `“${table.timeColumn}”`;
  $('table-meta').textContent =
    `${settings.source.name}: ${table.rows} rows · time column ${time} · sample rate ${rate}`;

  const warnings = $('warnings');
  warnings.replaceChildren(...table.warnings.map((text) => element('li', {}, text)));

  const fields = ['n', 'mean', 'variance', 'std', 'min', 'max', 'skewness', 'kurtosis'];
  const rows = table.columns.map((name, i) => {
    const stats = table.stats[i];
    const label = name === table.timeColumn ? `${name} (time)` : name;
    const cells = fields.map((field) =>
      element('td', { 'data-field': field, 'data-value': String(stats[field]), title: String(stats[field]) },
        field === 'n' ? String(stats.n) : formatNumber(stats[field])));
    return element('tr', { 'data-column': name }, element('th', { scope: 'row' }, label), ...cells);
  });
  $('summary').tBodies[0].replaceChildren(...rows);
  $('columns').hidden = false;
}

function element(tag, attributes, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) node.setAttribute(key, value);
  node.append(...children);
  return node;
}

/** Seven significant digits, exponent form outside 1e-3…1e7; a dash for NaN (e.g. the
 * skewness of a constant column). */
function formatNumber(value) {
  if (!Number.isFinite(value)) return '—';
  if (value === 0) return '0';
  const magnitude = Math.abs(value);
  if (magnitude < 1e-3 || magnitude >= 1e7) return value.toExponential(6);
  return String(Number(value.toPrecision(7)));
}

function formatBytes(n) {
  if (n < 1024) return `${n} B`;
  if (n < 1024 ** 2) return `${(n / 1024).toFixed(1)} KiB`;
  return `${(n / 1024 ** 2).toFixed(1)} MiB`;
}

window.gyrokit = {
  report: null,
  settings: null,
  /** Loads a File or Blob as if it had been dropped on the page. */
  load: loadFile,
};

$('file').addEventListener('change', (event) => {
  const [file] = event.target.files;
  // Cleared so that choosing the same file again (after editing it, say) loads it again.
  event.target.value = '';
  if (file) loadFile(file);
});

const drop = $('drop');
for (const type of ['dragenter', 'dragover']) {
  drop.addEventListener(type, (event) => {
    event.preventDefault();
    drop.classList.add('over');
  });
}
for (const type of ['dragleave', 'drop']) {
  drop.addEventListener(type, () => drop.classList.remove('over'));
}
drop.addEventListener('drop', (event) => {
  event.preventDefault();
  const [file] = event.dataTransfer.files;
  if (file) loadFile(file);
});
// A file dropped beside the zone must not make the browser navigate away from the page.
window.addEventListener('dragover', (event) => event.preventDefault());
window.addEventListener('drop', (event) => event.preventDefault());

coreReady.then(
  () => {
    if (document.body.dataset.state === 'idle') showStatus('Ready: choose or drop a CSV file.');
  },
  (error) => showError(error.message),
);
